# populated by the compare issue
