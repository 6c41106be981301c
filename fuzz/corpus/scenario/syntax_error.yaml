t_end: [1
