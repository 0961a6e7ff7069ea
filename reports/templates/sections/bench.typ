#import "/lib.typ": *
#let d = data.bench

= Will it work on the bench?
The analysis so far is of the paper's idealisation: a continuous observer and controller
reading a perfect e-skin. On the bench they run on a processor at #d.rate_hz Hz, read the
e-skin with a latency of #d.latency_ms ms, and the e-skin's scale and bias drift. Here the
design is judged on that loop: a continuous-discrete EKF (Joseph update at each sample, RK4
prediction between), the lift inversion and a backward-Euler PI, with the pressure command
held between samples and applied after the latency (notes S1-S8). The margins come from the
exact discrete linearisation at #d.F_ref N and alpha = #d.alphas_deg deg (worst over them),
the gust ratio from a nonlinear sampled run.

#intro[E-skin scale: the slope error g of the reading about the trim curvature (the e-skin
reads right at the trim, so the operating point stays). Delay margins are the extra delay
tolerated beyond the latency.]
#small(datatable(
  columns: if d.compared { (1fr, auto, 7.5em, 7.5em) } else { (1fr, auto, 7.5em) },
  align: if d.compared { (left, left, right, right) } else { (left, left, right) },
  header: ([quantity], [unit], ..d.labels.map(l => [#l])),
  rows: d.rows.map(r => (r.what, r.unit, ..r.cells)),
))
#fig("bench-region", [Stability region of this design in latency and e-skin slope error at
  #d.rate_hz Hz: between the lines the discrete linearisation is stable; markers are
  nonlinear sampled runs of a small lift-reference step (o converged, x diverged, ? no
  clear verdict within 8 s).])

== The e-skin error budget
#if d.budget.available [
  With the continuous loop, a true e-skin error (the reading g theta + b, the steady state
  moving with it) leaves a steady state inside the pressure limits for a scale in
  #d.budget.scale and a bias in #d.budget.bias mrad. Each mrad of bias moves the steady
  lift by #d.budget.per_mrad mN, each percent of scale by #d.budget.per_percent mN
  (notes L4, L7).
] else [
  The budget's static reading does not apply to this design: #d.budget.note
]

*Verdict.* #d.verdict
