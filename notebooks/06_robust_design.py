# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 06 · Will it work on the bench? From the paper's design at 100 Hz to a robust one
#
# The paper's observer and controller are continuous and read a perfect e-skin. On the
# bench they run on a processor: the e-skin is sampled (the paper's tuning assumes
# 100 Hz, R = σ²/f_s), read with a latency, and its scale and bias drift with
# temperature, hydration and creep of the silicone. Notebook 04 found the loop fragile
# where the e-skin enters: broken there, its phase margin is 2–8° and its delay margin
# about 14 ms. This notebook asks whether the paper's design survives the bench (100 Hz,
# 20 ms of latency, an e-skin scale anywhere in [0.9, 1.1]) and, since it does not,
# what design does and what that costs.

# %%
# %matplotlib inline

import warnings

import matplotlib.pyplot as plt
import numpy as np

import wingctl
from wingctl import plots
from wingctl.analysis import Analyser, robustness_summary
from wingctl.disturbances.gusts import PAPER_GUSTS
from wingctl.params.spec import DesignSpec
from wingctl.sampled import SampledAnalyser, Sampling, simulate_sampled
from wingctl.sampled.region import pivot_bias, scale_range, stability_region
from wingctl.studies.bench import bench_design, tuned_design

paper = wingctl.WingParams()
spec = DesignSpec()
bench = Sampling(spec.sample_rate_hz, spec.latency_s)
print(
    f"bench: {bench.rate_hz:g} Hz, latency {bench.latency_s * 1e3:g} ms; e-skin scale in "
    f"[{spec.eskin_scale_min:g}, {spec.eskin_scale_max:g}]"
)

# %% [markdown]
# ## The digital loop
# The processor runs a continuous–discrete EKF on the paper's process model (Eqs. (29)
# and (30)). At each sample $k$ it corrects with the new reading $y_k$, in Joseph form so
# that the covariance stays symmetric and positive definite:
#
# $$ K_k = \Sigma_k^- C^\top \left(C \Sigma_k^- C^\top + R_d\right)^{-1}, \qquad
#    R_d = R\, f_s, $$
#
# $$ \hat z_k^+ = \hat z_k^- + K_k \left(y_k - h(\hat z_k^-)\right), \qquad
#    \Sigma_k^+ = (I - K_k C)\,\Sigma_k^- (I - K_k C)^\top + K_k R_d K_k^\top, $$
#
# and between samples it predicts $\dot{\hat z} = f(\hat z, P_k)$ and
# $\dot\Sigma = A\Sigma + \Sigma A^\top + Q$ with RK4. The lift inversion gives
# $\theta_{ref}$ from $\hat\alpha$, and the PI is discretised by backward Euler,
# $I_{k+1} = I_k + T\,(k_i e_k + k_t (P_{cmd,k} - P_{raw,k}))$ with saturation and
# anti-windup as in the continuous block. The command is held for one period and reaches
# the actuator $L$ seconds after its sample. All of it is one CasADi function, the same one
# the exported C runs (notes S1–S8).
#
# Linearised at the trim, the plant is discretised exactly (zero-order hold, the latency
# splitting the hold interval) and closed with the Jacobian of that function. Broken at
# the e-skin, here is the paper's loop, continuous and on the bench:

# %%
continuous = Analyser(paper).analyse(paper.F_ref, 0.0)
sampled = SampledAnalyser(paper, bench)
m_c = robustness_summary(continuous, paper)
m_s = sampled.margins(paper.F_ref, 0.0)
lo_c, hi_c = m_c["gain_range"]["theta_meas"]
lo_s, hi_s = m_s["theta_meas"].gain_range
print(
    f"continuous: e-skin gain range [{lo_c:.4f}, {hi_c:.3f}], "
    f"delay margin {m_c['delay_margin_s']['theta_meas'] * 1e3:.1f} ms"
)
print(
    f"100 Hz, 20 ms: e-skin gain range [{lo_s:.4f}, {hi_s:.3f}], "
    f"delay margin beyond the latency {m_s['theta_meas'].delay_margin_s * 1e3:.1f} ms"
)

w = np.logspace(-1, 2.4, 400)
fig, (ax_m, ax_p) = plt.subplots(2, 1, figsize=(6, 4.4), sharex=True)
loops = (
    (continuous.loop_theta, "continuous"),
    (sampled.loop_transfer("theta_meas", paper.F_ref, 0.0), "100 Hz, 20 ms"),
)
for L, label in loops:
    H = L(np.exp(1j * w * L.dt) if L.dt else 1j * w)
    ax_m.semilogx(w, 20 * np.log10(np.abs(H)), label=label)
    ax_p.semilogx(w, np.degrees(np.unwrap(np.angle(H))), label=label)
ax_m.axhline(0, color="0.5", lw=0.8, ls="--")
ax_p.axhline(-180, color="0.5", lw=0.8, ls="--")
ax_m.set(ylabel="|L| at the e-skin (dB)")
ax_p.set(xlabel="frequency (rad/s)", ylabel="phase of L (deg)", ylim=(-400, -90))
ax_m.legend()
plt.show()

# %% [markdown]
# Up to about 4 rad/s the loop gain at the e-skin sits at 0 dB with its phase at −180°:
# the Nyquist curve runs along the critical point. The sampled loop keeps the continuous
# one's lower limit exactly: it is a static
# divergence (note L4). At rest the loop closes through
# $g^* = 1/(1 + a_\alpha F_\theta/F_\alpha)$ with $a_\alpha = \partial\theta/\partial\alpha$:
# an e-skin reading 5 % low makes the observer read the curvature deficit as an angle of
# attack that the controller then chases. The latency instead cuts the upper limit, from
# 2.17 to about 1.5, because the phase near crossover (above) falls further.
#
# ## The paper's design on the bench: the stability region
# Sweeping the latency at 100 Hz gives the stable band of e-skin slope errors $g$ (the
# reading $g\theta + b$ with $b = (1-g)\theta^*$, so the operating point stays). The
# markers are nonlinear sampled runs of a small step of the lift reference.

# %%
region = stability_region(paper, rate_hz=bench.rate_hz)
plots.plot_stability_region(region)

# %% [markdown]
# Every simulated verdict agrees with the linear boundary (a test checks this on a grid).
# At 20 ms the band is about [0.95, 1.49]: the required [0.9, 1.1] does not fit, at any
# latency, because the lower edge does not move. The paper's design would go unstable on
# the bench the first time the e-skin read 5 % low.
#
# ## The one knob that moves the lower limit: a leak on the disturbance model
# The paper models α as a random walk, $\dot\alpha = 0$. A leak
# $\dot\alpha = -\alpha/T_\alpha$ (`WingParams.T_alpha`, note L8) stops the observer from
# integrating a curvature error into α̂ for ever. Here is the e-skin's stable range on the
# bench against $T_\alpha$, with the paper's Q and with a tenth of its Q_α:

# %%
T = np.array([0.3, 0.5, 1.0, 2.0, 5.0, 20.0, np.inf])
fig, ax = plt.subplots(figsize=(6, 3.2))
for q, style in ((1.0, "-"), (0.1, "--")):
    Qd = (paper.Q_diag[0], paper.Q_diag[1], q * paper.Q_diag[2])
    lows = []
    for Ta in T:
        an = SampledAnalyser(paper.replace(T_alpha=float(Ta), Q_diag=Qd), bench)
        ok = an.stable(paper.F_ref, 0.0)
        lows.append(scale_range(an, paper.F_ref, 0.0)[0] if ok else np.nan)
    x = np.where(np.isinf(T), 100.0, T)
    ax.semilogx(x, lows, "o" + style, label=f"Q_alpha x {q:g}")
ax.axhline(spec.eskin_scale_min, color="0.4", ls=":", label="spec: 0.9")
ax.set(
    xlabel="leak time constant T_alpha (s); 100 = no leak (the paper)",
    ylabel="lowest stable e-skin scale",
)
ax.legend()
plt.show()

# %% [markdown]
# Without a leak (right) the limit sits at 0.95 whatever Q is. A leak of half a second with
# the paper's Q, or of about a second with a tenth of its Q_α, brings it below 0.9. The
# price is that a leaky α̂ no longer holds a steady α: the observer now forgets a constant
# gust, so part of the steady rejection is lost.
#
# ## The tuned design
# `wingctl tune` searches the PI gains, the EKF's Q and $T_\alpha$ for the smallest gust
# RMSE under hard constraints: a disk margin of 0.3 and a delay margin at every break,
# across the envelope, for every e-skin scale in [0.9, 1.1], verified on the sampled loop
# (notes T1–T5). Its default run (320 designs, about ten minutes on two cores) wrote
# `examples/tuned_100hz.toml`; here it is beside the paper's design, on the bench:

# %%
tuned = tuned_design()  # examples/tuned_100hz.toml
with warnings.catch_warnings():  # the gust family saturates by design (N16)
    warnings.simplefilter("ignore", wingctl.SaturationWarning)
    designs = [bench_design("paper's design", paper, bench), bench_design("tuned", tuned, bench)]
for d in designs:
    met = d.meets(spec)
    print(
        f"{d.label:>15}: e-skin scales [{d.scale_range[0]:.3f}, {d.scale_range[1]:.3f}], "
        f"e-skin disk margin {d.margins['theta_meas']['disk']:.3f}, "
        f"gust RMSE ratio {d.rmse_ratio:.3f}; "
        + (
            "meets the bench spec"
            if all(met.values())
            else "fails: " + ", ".join(k for k, ok in met.items() if not ok)
        )
    )

# %% [markdown]
# ## At the corners: an e-skin 10 % off, 20 ms late
# The proof is a nonlinear sampled run through the paper's gusts (a calibrated gust
# family, N16) with the e-skin's slope 10 % low and 10 % high.

# %%
t = PAPER_GUSTS.time(0.01)
alpha = PAPER_GUSTS.alpha(t)
fig, axes = plt.subplots(1, 2, figsize=(8, 3.2), sharey=True)
for ax, (label, p) in zip(axes, (("paper's design", paper), ("tuned", tuned)), strict=True):
    an = SampledAnalyser(p, bench)
    for g_e in (spec.eskin_scale_min, 1.0, spec.eskin_scale_max):
        b = pivot_bias(an, g_e, p.F_ref, 0.0)
        with warnings.catch_warnings():  # the gust family saturates by design (N16)
            warnings.simplefilter("ignore", wingctl.SaturationWarning)
            r = simulate_sampled(p, bench, t, alpha, eskin_scale=g_e, eskin_bias=b)
        ax.plot(r.time, r.signal("F_l"), lw=1, label=f"g = {g_e:g}")
    ax.axhline(p.F_ref, color="0.5", lw=0.8, ls="--")
    ax.set(title=label, xlabel="t (s)", ylim=(-0.2, 0.6))
axes[0].set_ylabel("lift F_l (N)")
axes[1].legend()
plt.show()

# %% [markdown]
# With the e-skin 10 % low the paper's design is unstable: its slow divergent mode pulls
# the lift away from the reference through the gusts until the pressure sits at a limit
# (0.33 N at the end). The tuned design rides through all three cases alike, but look at
# what it rejects: its lift swings almost as far as the wing's at constant pressure. The
# margins were bought with the rejection.
#
# ## Conclusion: what to build
# **Decision: build the paper's structure with an e-skin calibrated in situ, and keep the
# tuned design as the fail-safe mode, not as the controller.**
#
# - The paper's design cannot be deployed on a 100 Hz e-skin that may drift by 10 %: its
#   lower e-skin limit of 0.95 is static (no PI gains and no sample rate move it), and a
#   20 ms latency narrows the band to about [0.975, 1.45] over the envelope. It keeps its
#   gust rejection on the bench (RMSE ratio 0.68) only while the e-skin stays in that band,
#   so the e-skin's scale must be re-identified on the bench (`wingctl calibrate dynamics`)
#   and monitored.
# - The tuned design (`examples/tuned_100hz.toml`) is stable for any scale in [0.9, 1.1]
#   at 100 Hz and 20 ms with a disk margin of 0.3, but its gust ratio is 0.89 and its leaky
#   disturbance model leaves about 0.1 N of steady lift error at the envelope's ends. It is
#   the safe mode to switch to when the e-skin's calibration cannot be trusted.
# - Getting both margin and rejection needs a change of structure, not of gains (note T5).
#
# Export either design for the bench with `wingctl export --c ctrl/ --config FILE`.
