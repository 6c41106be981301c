# Law (12) written as expressions (type: expression), next to the built-in law and a variant
# that enters cases b and c only at a 10 % margin. Run: hytrack simulate examples/scenarios/expression-law.yaml
# Variables: t, r1, r2, x1, x2, f_r, f_x, u_ff, Va, Vb, Vc (11), kp, kd, eps, and the constants.
name: expression-law
controllers:
  - dissipative
  - name: twelve-as-text
    type: expression
    switching: ["r2", "Vb - Va", "Vc - Va"]
    modes:
      - {signs: ["++*", "-*+"], control: "-f_x + (u_ff + f_r) - kp*(x1 - r1) - kd*(x2 - r2)"}
      - {signs: "+-*", control: "-f_x - (u_ff + f_r)/eps - kp*(x1 + r1/eps) - kd*(x2 + r2/eps)"}
      - {signs: "-*-", control: "-f_x - eps*(u_ff + f_r) - kp*(x1 + eps*r1) - kd*(x2 + eps*r2)"}
  - name: margin-10
    type: expression
    switching: ["r2", "Vb - 0.9*Va", "Vc - 0.9*Va"]
    modes:
      - {signs: ["++*", "-*+"], control: "-f_x + (u_ff + f_r) - kp*(x1 - r1) - kd*(x2 - r2)"}
      - {signs: "+-*", control: "-f_x - (u_ff + f_r)/eps - kp*(x1 + r1/eps) - kd*(x2 + r2/eps)"}
      - {signs: "-*-", control: "-f_x - eps*(u_ff + f_r) - kp*(x1 + eps*r1) - kd*(x2 + eps*r2)"}
