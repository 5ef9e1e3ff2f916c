#pragma once

#include <span>
#include <string>

#include "dvs/core/motion/pose_lookup.hpp"
#include "dvs/core/sensors/sensor_log.hpp"

// The flow a pure camera rotation predicts between two frames, on the network's flow grid, and
// the residual input built from it (issue 13). A model fed the measured flow minus the flow its
// own measured rotation predicts does not have to learn the rotation-to-flow geometry: with an
// exact gyro and a static scene the residual is near zero, a clock offset or a bias shows as
// exactly that error, and parallax shows as residual too.
namespace dvs::core::model {

// What the network's flow input holds (weight header "model.flow_input").
enum class FlowInputKind { kRaw, kResidual };
const char* to_string(FlowInputKind kind);  // "raw", "residual"
// Throws std::invalid_argument for anything but "raw" or "residual".
FlowInputKind flow_input_kind_from_string(const std::string& text);

// One frame pair: frame k−1 (prev) and frame k, each given by its centre time; a row y of either
// frame is read at centre + readout·(y/H − 1/2) (FrameTiming: centre = start + readout/2, row y
// at start + readout·y/H, as warp_mesh.hpp reads it; a negative readout is bottom to top). `camera`
// is the pinhole of the frames.
struct FlowPairGeometry {
  TimeNs prev_centre_ns = 0;
  TimeNs centre_ns = 0;
  TimeNs readout_ns = 0;
  Intrinsics camera;
};

// The rotation-predicted flow [4][h][w] in flow_input's layout and units (forward x, y, then
// backward x, y; pixels over the frame's width / height). Cell (x, y) stands for the frame point
// ((x + ½)·W/w, (y + ½)·H/h), where flow_loss evaluates it too. With R(q) world→camera (the
// warp's convention, H = K·R(V)·R(q)⁻¹·K⁻¹), a point p of frame a is the direction
// R(q_a(t_row(p)))⁻¹·K⁻¹·p, seen in frame b at K·R(q_b(t_row(p')))·d; p' is found by fixed-point
// steps on its own row time. The flow is p' − p. Forward: a = k−1, b = k; backward the reverse.
// Points whose direction falls behind frame b's camera get zero.
void rotation_flow(const PoseSource& poses, const FlowPairGeometry& pair, int w, int h,
                   std::span<float> out);

// flow −= rotation_flow(...) in place: the residual input. The one call dvs_train (on the
// measured, possibly corrupted, poses) and the learned predictor (dvs_run, the sweeps: on the
// gyro's poses) both make.
void subtract_rotation_flow(const PoseSource& poses, const FlowPairGeometry& pair, int w, int h,
                            std::span<float> flow);

}  // namespace dvs::core::model
