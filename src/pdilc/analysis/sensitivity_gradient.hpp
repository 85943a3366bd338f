#pragma once
// The gradient of the sensitivity peak Ms = max_w |S(e^{jw})| (sensitivity.hpp) with respect to
// the axis' feedback PID. Where the peak is a single smooth maximum, the envelope theorem gives
// it at the peak frequency w* held fixed:
//   |S| = 1 / |T|, T = 1 + G C:  d|S|/dtheta = -Re(conj(T) G dC/dtheta) / |T|^3,
//   dC/dkp = 1, dC/dki = Ts / (1 - z^-1), dC/dkd = (1 - z^-1) / Ts,  z = e^{jw*}.
// (Where two peaks are equal the maximum has a kink: the gradient is then of the one found.)
#include "pdilc/analysis/sensitivity.hpp"
#include "pdilc/plants/pid.hpp"

namespace pdilc {

// dMs/dkp, dMs/dki, dMs/dkd at `peak` (from sensitivity_peak(loop)).
PidGains sensitivity_peak_gradient(const AxisLoop& loop, const SensitivityPeak& peak);

}  // namespace pdilc
