// wingctl design report. Data and figures are written next to this file by
// wingctl.report.build_report; nothing here needs the network or system fonts.
#let data = json("data.json")
#set document(title: "wingctl design report: " + data.name, author: "wingctl", date: none)
#set page(paper: "a4", margin: (x: 2.2cm, y: 2.4cm),
  numbering: "1", number-align: right,
  header: context { if counter(page).get().first() > 1 [
    #set text(size: 8pt, fill: luma(110))
    wingctl design report #h(1fr) #data.name
  ] })
#set text(font: "Libertinus Serif", size: 10pt, lang: "en")
#set par(justify: true)
#set heading(numbering: "1.1")
#show heading.where(level: 1): it => { pagebreak(weak: true); it; v(0.3em) }
#show raw: set text(font: "DejaVu Sans Mono", size: 8.5pt)
#set table(stroke: 0.4pt + luma(170), inset: 4pt)
#show table.cell.where(y: 0): set text(weight: "bold")

#let fig(name, caption, width: 100%) = figure(image(name + ".svg", width: width), caption: caption)
#let small(body) = text(size: 8.5pt, body)

// -- title page ---------------------------------------------------------------------------
#page(numbering: none, header: none)[
  #v(5cm)
  #text(size: 24pt, weight: "bold")[wingctl design report]
  #v(0.4cm)
  #text(size: 14pt)[Gust estimation and rejection on a proprioceptive soft morphing wing]
  #v(1.6cm)
  #grid(columns: (auto, 1fr), gutter: 8pt,
    [*Configuration*], [#data.name],
    [*Content hash*], [#raw(data.hash)],
    [*Lift reference*], [#data.F_ref N],
    [*Built with*], [#small(data.versions)],
  )
  #v(1fr)
  #small[
    Reproduces and extends Cook et al., _Gust Estimation and Rejection with a Disturbance
    Observer for Proprioceptive Underwater Soft Morphing Wings_. Every number in this
    report is computed by wingctl from the configuration above; the content hash
    identifies the configuration, the gust family and the software versions, so the same
    inputs always give the same report.
  ]
]

#outline(indent: auto, depth: 2)

= Summary: the paper's numbers beside this design's
Each row is a number the paper states, beside wingctl's value for this configuration.
For a configuration other than the paper's wing, the differences show what the design
changes.
#small(table(columns: (auto, auto, auto, auto, auto),
  align: (left, right, right, right, left),
  [quantity], [paper], [wingctl], [difference], [unit],
  ..data.summary.map(r => (r.name, r.paper, r.wingctl, r.rel, r.unit)).flatten()
))

= Model
== Parameters
Every constant of the model, with its unit and the equation or section of the paper it
comes from.
#small(table(columns: (auto, auto, auto, auto, 1fr),
  align: (left, right, left, left, left),
  [symbol], [value], [unit], [source], [meaning],
  ..data.params.map(r => (raw(r.name), r.value, r.unit, r.source, r.doc)).flatten()
))

== Derived quantities
#small(table(columns: (1fr, auto, auto, auto), align: (left, right, left, left),
  [quantity], [value], [unit], [from],
  ..data.model.derived.map(r => (r.name, r.value, r.unit, r.source)).flatten()
))

== Table I validation
The model's equilibrium curvature at each cluster of Table I (pressure and angle of
attack as measured): RMS error #data.model.table_i_rms_mrad mrad, largest
#data.model.table_i_max_mrad mrad.
#small(table(columns: 5, align: right,
  [theta (rad)], [alpha (rad)], [P (Pa)], [model theta (rad)], [error (mrad)],
  ..data.model.table_i.map(r => (r.theta, r.alpha, r.P, r.model, r.err)).flatten()
))
#fig("table_i", [Equilibrium curvature over pressure, model (lines) and Table I (dots).], width: 80%)

== Lift and torque fits
The linear fits used by the plant, beside the fits recomputed by the thin-airfoil route
(corrective maps to Table I, planes over #data.model.fit_region).
#small(table(columns: 5, align: (left, right, right, right, left),
  [coefficient], [used], [thin-airfoil refit], [difference], [unit],
  ..data.model.fits.map(r => (raw(r.name), r.used, r.tat, r.rel, r.unit)).flatten()
))

= Disturbance observer
The EKF starts from a wrong estimate and follows pressure and angle-of-attack steps.
After the start and each alpha step, |alpha_hat - alpha| falls below 1 mrad for good
within #data.observer.convergence.join(", ") s. The pressure steps move the estimate by
at most #data.observer.shift rad. The smallest covariance eigenvalue along the run is
#data.observer.min_eig, and the steady alpha gain is #data.observer.gain 1/s (theory
sqrt(Q22/R) = #data.observer.gain_theory).
#fig("observer", [The observer test: curvature, pressure, angle of attack and its estimate.])

= Gust rejection
== Steps of the angle of attack
Steady lift error (N) at the end of each plateau: with control, at constant pressure, and
the static model's value at constant pressure.
#small(table(columns: 4, align: right,
  [alpha (deg)], [controlled], [constant pressure], [static model],
  ..data.steps.map(r => (r.alpha, r.controlled, r.uncontrolled, r.static)).flatten()
))
#fig("steps", [Angle-of-attack steps: estimate (top); lift with and without control (bottom).])

== Steady lift error over alpha
The controller holds the lift in steady state for alpha from #data.rejection_range.at(0)
to #data.rejection_range.at(1) deg. Outside that range the pressure sits at its limit
(hatched bars), and control still reduces the error.
#fig("bar", [Steady lift-coefficient error with and without control.])

== Gusts
#data.gusts.count 1-cosine gusts of #data.gusts.amplitude_deg deg lasting
#data.gusts.duration s. The lift RMSE is *#data.gusts.rmse_controlled N* with control and
*#data.gusts.rmse_uncontrolled N* at constant pressure (ratio #data.gusts.ratio). The
peak errors are #data.gusts.peak_controlled N and #data.gusts.peak_uncontrolled N. The
pressure command sits at a limit for #data.gusts.saturation_time s.
#fig("gusts", [Lift through the gust train.])

== Sensitivity to the gust
#fig("sensitivity", [Lift RMSE with and without control, and their ratio, over gust amplitude and duration.])

= Linear analysis
The loop is linearised at the trim for #data.F_ref N and alpha = 0. The loop transfer
function is broken at the pressure command and includes the observer, lift-inversion and
controller path.

== Margins and bandwidths
#let la = data.analysis
#small(table(columns: (1fr, auto, auto), align: (left, right, left),
  [quantity], [value], [unit],
  [phase margin at the pressure command], [#la.pm], [deg],
  [gain crossover], [#la.wc], [rad/s],
  [gain margin], [#la.gm], [dB],
  [phase crossover], [#la.wg], [rad/s],
  [stability margin (smallest distance to -1)], [#la.sm], [],
  [bandwidth P_cmd to theta (actuated wing)], [#la.bw_P], [rad/s],
  [bandwidth theta_ref to theta (curvature loop)], [#la.bw_ref], [rad/s],
  [gust rejection: -3 dB of the error ratio], [#la.rej_bw], [rad/s],
  [gust rejection stops helping above], [#la.rej_limit], [rad/s],
  [peak amplification of faster gusts], [#la.rej_peak], [],
  [phase margin at the e-skin measurement], [#la.pm_eskin], [deg],
  [lowest e-skin gain that keeps the loop stable], [#la.gain_lower_eskin], [],
))
The loop broken at the pressure command has comfortable margins. The PI zero cancels the
actuator pole (Kp/Ki = tau_p). Broken at the e-skin measurement, which the observer and
the controller both read, the loop is fragile: a sensor gain below #la.gain_lower_eskin
destabilises it. The observer inverts the small sensitivity of the curvature to alpha, so
a calibration error of the e-skin is amplified into the estimate.
#fig("bode", [Bode plot of the loop broken at the pressure command and at the curvature measurement, with margins.])

== Poles and separation
Closed-loop poles with alpha known (the controller's loop): #la.known_alpha_poles rad/s.
The observer's error poles (A - KC at the steady covariance): #la.observer_poles rad/s.
With the observer in the loop, the closed-loop poles are these two sets together with the
covariance modes (sums of pairs of observer poles): the separation principle holds for
the linearisation.

== Envelope
#la.n_points operating points across the full-rejection alpha range of each lift
reference. The largest real part of any closed-loop pole is #la.max_pole_real rad/s. At
the pressure command the phase margin is at least #la.pm_min deg and the gain margin at
least #la.gm_min dB.
#small(table(columns: 8, align: right,
  [F_ref (N)], [alpha (deg)], [PM (deg)], [GM (dB)], [crossover (rad/s)], [PM e-skin (deg)],
  [rejection limit (rad/s)], [slowest pole (rad/s)],
  ..la.envelope.map(r => (r.F_ref, r.alpha, r.pm, r.gm, r.wc, r.pm_eskin, r.rej, r.slow)).flatten()
))
#fig("envelope_poles", [Closed-loop poles over the envelope.])
#fig("envelope_maps", [Margins and the rejection limit over the envelope.])

= Appendix: paper notes
#set text(size: 9pt)
#include "notes.typ"
