# The paper's Section V example (as paper.yaml) with the two schools side by side:
# the paper's switching law (12) and the PD, against reference spreading (interim mode) and the
# hybrid PD with impact detection. Change the spreading laws' options per law, e.g.
#   hytrack simulate examples/scenarios/schools.yaml --set controllers.hybrid-pd.detection_delay=0.01
name: schools
description: Law (12) and PD against reference spreading and the hybrid PD on the paper's example.
controllers:
  - pd
  - dissipative
  - name: reference-spreading   # interim mode: ante feedforward, no velocity feedback in between
    interim: true
    detection_delay: 0          # [s] the plant's impact is known this long after it happens
    window_fraction: 0.25       # Δ = 0.25 × the shortest interval between reference impacts
    extension: auto             # the extensions from the run's own reference (integrated here)
  - name: hybrid-pd             # the same law without the interim mode
    detection_delay: 0
