#pragma once
// Signal conditioning the later stages use on markers and forces (docs/io.md, "Filters").
//
// lowpass_zero_lag is the biomechanics "zero-lag 4th-order Butterworth": a 2nd-order Butterworth
// low-pass run forward and then backward over the signal, so the phase cancels and the magnitude is
// squared (4th order overall). The design cutoff is corrected (divided by 0.802, Winter, Biomechanics
// and Motor Control of Human Movement, 4th ed., 2009, §3.4.4.3) so that the whole two-pass filter is
// -3 dB at the cutoff asked for. Ends are padded with an odd reflection (six periods of the cutoff
// long, or the whole run when shorter) and the filter starts in the steady state of the first padded
// sample, so a constant or a straight line passes unchanged (to 1e-9 of its slope per sample).
//
// Missing samples (NaN) are never invented: each run of finite samples is filtered on its own and the
// gaps stay NaN.
#include <Eigen/Core>
#include <span>
#include <vector>

#include "hdm/io/motion_data.h"

namespace hdm {

// Filters `x` (sampled at rate_hz) in place. Throws hdm::Error unless 0 < cutoff_hz < 0.802 *
// rate_hz / 2 (the corrected design cutoff must stay below Nyquist). keep_edge_curvature: the odd
// reflection at each end also carries on the curvature of the parabola fitted to the samples within
// one period of the cutoff (5 at least), fading over twice that, so that a signal that is
// accelerating at an end keeps its acceleration there; the plain odd reflection has none at the joint,
// and inverse dynamics, which differentiates the filtered angles twice, read the first and last frames'
// accelerations as zero (the forces there as the body weight).
void lowpass_zero_lag(std::span<double> x, double rate_hz, double cutoff_hz, bool keep_edge_curvature = false);

// The least-squares parabola through n samples read from x0 with `stride` (+1 forward, -1 backward):
// its second-order coefficient per sample squared (the acceleration is 2 curvature rate^2), and the
// RMS of what it leaves. n >= 3.
struct ParabolaFit {
  double curvature = 0.0;
  double rms = 0.0;
};
ParabolaFit fit_parabola(const double* x0, std::ptrdiff_t stride, std::size_t n);

// Every coordinate of every marker (each gap-free run separately).
MarkerData lowpass_markers(const MarkerData& markers, double cutoff_hz);

// Every analog channel.
AnalogData lowpass_analog(const AnalogData& analog, double cutoff_hz);

// Force and moment of every plate; the centre of pressure and free moment are then recomputed from
// the filtered wrench (filtering the COP itself would smear it where the force is small). Plates
// without geometry (type 0) have their force, COP and free moment filtered directly.
std::vector<ForcePlate> lowpass_force_plates(const std::vector<ForcePlate>& plates, double cutoff_hz);

// Values of the rows of `x` (samples x channels, sample i at t = i / in_rate_hz) at t = j / out_rate_hz
// for j = 0 .. out_count - 1, by linear interpolation; times past the last sample take the last
// sample. Low-pass first when reducing the rate (the helpers below do).
Eigen::MatrixXd resample_linear(const Eigen::MatrixXd& x, double in_rate_hz, double out_rate_hz, int out_count);

// Analog channels at the marker rate (`frames` samples at `rate_hz`). `antialias_cutoff_hz`: < 0 (the
// default) filters at 0.4 x rate_hz before resampling, 0 does not filter, > 0 filters there.
AnalogData analog_at_rate(const AnalogData& analog, double rate_hz, int frames, double antialias_cutoff_hz = -1);

// Force plates at the marker rate, the same way (COP and free moment recomputed after resampling).
std::vector<ForcePlate> force_plates_at_rate(const std::vector<ForcePlate>& plates, double rate_hz, int frames,
                                             double antialias_cutoff_hz = -1);

}  // namespace hdm
