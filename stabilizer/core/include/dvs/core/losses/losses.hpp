#pragma once

#include <array>
#include <vector>

#include "dvs/core/losses/quat4.hpp"
#include "dvs/core/sensors/reference_camera.hpp"
#include "dvs/core/sensors/sensor_log.hpp"

// The unsupervised losses of docs/architecture.md §5, each a function of one step's network output
// Δq (the unit quaternion the network emits) with its exact gradient dL/dΔq written by hand.
// Everything else a loss reads (real poses, the previous virtual poses, flows) is a constant of the
// step: the virtual-pose feedback is detached in training, so a step's loss depends on that step's
// Δq only, and BPTT seeds each step's output with these gradients.
//
// All poses are relative to the step's anchor A = q_r(T − Δ) and have w >= 0 (the features'
// convention); the virtual pose of the step is v = Δq ⊗ v₋₁.
namespace dvs::core::losses {

struct StepPoses {
  Q4 v_prev1 = kIdentity;  // q_v(T − Δ) ⊗ A*
  Q4 v_prev2 = kIdentity;  // q_v(T − 2Δ) ⊗ A*
  std::vector<Q4> real;    // q_r(T + jΔ) ⊗ A* for j = −past … future
  int past = 10;

  const Q4& r(int j) const { return real.at(static_cast<std::size_t>(j + past)); }
  int future() const { return static_cast<int>(real.size()) - past - 1; }
};

// The camera of the frame (pixels) for protrusion and flow losses.
struct LossCamera {
  double fx = kReferenceCamera.fx, fy = kReferenceCamera.fy;
  double cx = kReferenceCamera.cx, cy = kReferenceCamera.cy;
  double width = kReferenceCamera.width, height = kReferenceCamera.height;
  static LossCamera from(const Intrinsics& k) {
    return {k.fx, k.fy, k.cx, k.cy, double(k.width), double(k.height)};
  }
  Intrinsics intrinsics() const {
    return {fx, fy, cx, cy, static_cast<int>(width), static_cast<int>(height)};
  }
};

// Each loss returns its value and writes dL/dΔq into *grad (overwritten; may be null).

// Σ_{j=−2..2} MSE(v, r_j), MSE over the 4 components (v taken with w >= 0).
double follow_loss(const Q4& dq, const StepPoses& p, Q4* grad, int half_window = 2);

// Σ_j g_j · MSE(v, r_j) over the whole window j = −past … future, g_j Gaussian (σ in steps)
// normalized over the window. Up to a constant this is the MSE between v and the g-weighted mean
// of the real poses: a pull toward the low-passed real path, which costs no smoothness. Not in the
// reference. C1, C2 and protrusion are blind to a constant offset inside the crop margin, and
// models trained with them settle on one (0.6° in yaw here), which wastes margin on one side and
// lowers the measured FOV ratio.
double centring_loss(const Q4& dq, const StepPoses& p, Q4* grad, double sigma_steps = 2.5);

// θ·sigmoid(100(θ − 6°)), θ = 2·acos(|v·r_0|) the angle between v and r_0.
double angle_loss(const Q4& dq, const StepPoses& p, Q4* grad,
                  double threshold_rad = 0.10471975511965977, double sharpness = 100.0);

// MSE(Δq, identity), Δq taken with w >= 0.
double c1_smooth_loss(const Q4& dq, Q4* grad);

// MSE(Δq, v₋₁ ⊗ v₋₂*), both taken with w >= 0.
double c2_smooth_loss(const Q4& dq, const StepPoses& p, Q4* grad);

struct ProtrusionOptions {
  double inset = 0.08;   // corners at inset and 1 − inset of the frame
  double margin = 0.04;  // allowed band [margin, 1 − margin] after mapping
  std::vector<int> steps{0, 2, 4, 6, 8};
  // Gaussian σ = 2.5 steps normalized over −10…10, at the steps above.
  std::vector<double> weights{0.0723, 0.0683, 0.0579, 0.0438, 0.0297};
};

// Σ_i g_i · min(1, max over the inset corners c of |outside(P_i(c))|²), with
// P_i = K·R(v_i)·R(r_i)⁻¹·K⁻¹ normalized by the frame size, v_0 = v and v_{i+2} = Δq⊗Δq⊗v_i
// (the step's rotation extrapolated between poses). outside() is each coordinate's distance
// outside [margin, 1 − margin].
double protrusion_loss(const Q4& dq, const StepPoses& p, const LossCamera& cam, Q4* grad,
                       const ProtrusionOptions& options = {});

// One flow pair at the network's flow resolution: frame k−1 → k (forward) and k → k−1
// (backward), planar [4][h][w] = (fwd x, fwd y, bwd x, bwd y), each normalized by the flow image
// size (x/w, y/h), the network's own input.
struct FlowPair {
  const float* flow = nullptr;
  int w = 0, h = 0;
  Q4 v_prev_frame = kIdentity;  // virtual pose of frame k−1 (detached) ⊗ A*
  Q4 r_prev_frame = kIdentity;  // real pose at frame k−1's centre ⊗ A*
};

// The optical-flow loss: frame meshes without rolling shutter or OIS, i.e. the homographies
// H = K·R(V)·R(r)⁻¹·K⁻¹ of frames k−1 and k (evaluated at every flow pixel, which is what the
// reference's mesh upsampled to flow resolution approximates). Each pixel of k−1 moved by the
// forward flow looks up frame k's map; the squared distance (frame-size normalized) to k−1's own
// map is averaged over pixels landing inside; the same backward; min(sum, 1).
// Frame k's real pose is r_0; its virtual pose is v = Δq ⊗ v₋₁.
double flow_loss(const Q4& dq, const StepPoses& p, const FlowPair& pair, const LossCamera& cam,
                 Q4* grad);

struct LossWeights {
  double follow = 0.0, angle = 0.0, c1 = 0.0, c2 = 0.0, protrusion = 0.0, flow = 0.0;
  double centring = 0.0;        // not part of any reference stage; see centring_loss
  double centring_sigma = 2.5;  // steps
  // The three training stages of §5 with the reference weights.
  static LossWeights stage(int stage);
};

enum LossTerm { kFollow, kAngle, kC1, kC2, kProtrusion, kFlow, kCentring, kLossTerms };
const char* loss_name(int term);

struct StepLoss {
  std::array<double, kLossTerms> terms{};  // unweighted values
  double total = 0.0;                      // weighted sum
  Q4 grad{};                               // d total / dΔq
};

// The weighted sum of the active terms (weight 0 terms are not evaluated; flow needs `pair`).
StepLoss step_loss(const Q4& dq, const StepPoses& p, const LossCamera& cam,
                   const LossWeights& weights, const FlowPair* pair,
                   const ProtrusionOptions& protrusion = {});

}  // namespace dvs::core::losses
