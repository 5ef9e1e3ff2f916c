#include "sweep_methods.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "dvs/core/model/stab_model.hpp"
#include "dvs/core/online/online_stabilizer.hpp"
#include "dvs/core/online/virtual_pose_predictor.hpp"
#include "dvs/core/smoothing/baselines.hpp"
#include "dvs/core/smoothing/crop_limit.hpp"
#include "dvs/core/training/gyro_corruption.hpp"

namespace dvs::bench_rm {
namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

std::vector<std::string> split_colon(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string part;
  while (std::getline(in, part, ':')) {
    out.push_back(part);
  }
  return out;
}

double positive_seconds(const std::string& v, const std::string& what, bool allow_zero) {
  std::size_t used = 0;
  double x = 0.0;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size() || !std::isfinite(x) || x < 0.0 || (!allow_zero && x == 0.0) || x > 10.0) {
    throw std::invalid_argument(what + ": expected seconds in " + (allow_zero ? "[0" : "(0") +
                                ", 10], got '" + v + "'");
  }
  return x;
}

core::TimeNs ns(double s) {
  return static_cast<core::TimeNs>(std::llround(s * 1e9));
}

}  // namespace

MethodSpec parse_method(const std::string& text) {
  const std::vector<std::string> p = split_colon(text);
  MethodSpec m;
  m.label = text;
  if (p.size() == 1 && p[0] == "none") {
    m.kind = MethodSpec::Kind::kNone;
  } else if (p.size() == 3 && p[0] == "eis") {
    m.kind = MethodSpec::Kind::kEis;
    m.tau_s = positive_seconds(p[1], text + ": time constant", false);
    m.lookahead_s = positive_seconds(p[2], text + ": look-ahead", true);
  } else if ((p.size() == 2 || p.size() == 3) && p[0] == "gaussian") {
    m.kind = MethodSpec::Kind::kGaussian;
    m.sigma_s = positive_seconds(p[1], text + ": sigma", false);
    if (p.size() == 3) {
      m.gaussian_lookahead_s = positive_seconds(p[2], text + ": look-ahead", true);
    }
  } else if (p.size() >= 3 && p.size() <= 5 && p[0] == "learned") {
    m.kind = MethodSpec::Kind::kLearned;
    m.label = p[1];
    m.weights = p[2];
    if (p.size() >= 4) {
      m.flow_mode = p[3];
    }
    if (m.flow_mode != "full" && m.flow_mode != "sensor" && m.flow_mode != "zeroflow") {
      throw std::invalid_argument(text + ": flow mode must be full, sensor or zeroflow");
    }
    if (p.size() == 5) {
      std::stringstream extras(p[4]);
      std::string kv;
      while (std::getline(extras, kv, ',')) {
        const std::size_t eq = kv.find('=');
        const std::string key = kv.substr(0, eq),
                          value = eq == std::string::npos ? "" : kv.substr(eq + 1);
        if (key == "st") {
          m.soft_threshold = positive_seconds(value, text + ": soft threshold", true);
        } else if (key == "warmup") {
          std::size_t used = 0;
          try {
            m.warmup_steps = std::stoi(value, &used);
          } catch (const std::exception&) {
            used = 0;
          }
          if (used == 0 || used != value.size() || m.warmup_steps < 0 || m.warmup_steps > 1000) {
            throw std::invalid_argument(text + ": warm-up steps must be an integer in [0, 1000]");
          }
        } else {
          throw std::invalid_argument(text + ": expected st=X or warmup=N, got '" + kv + "'");
        }
      }
    }
  } else {
    throw std::invalid_argument("method '" + text +
                                "': expected none, eis:TAU:LOOKAHEAD, gaussian:SIGMA[:LOOKAHEAD] "
                                "or learned:LABEL:FILE[:full|sensor|zeroflow[:st=X,warmup=N]]");
  }
  return m;
}

std::vector<core::Quat> run_method(const MethodSpec& m, const Clip& clip) {
  const core::PoseSource& real = clip.seq.real;
  const core::smoothing::OrientationFn fn = [&real](core::TimeNs t) { return real.at(t).q; };
  std::vector<core::Quat> out;
  switch (m.kind) {
    case MethodSpec::Kind::kNone:
      return clip.real;
    case MethodSpec::Kind::kEis: {
      core::smoothing::ExponentialOptions o;
      o.time_constant_ns = ns(m.tau_s);
      o.lookahead_ns = ns(m.lookahead_s);
      return core::smoothing::causal_exponential_path(fn, clip.times, o).q;
    }
    case MethodSpec::Kind::kGaussian: {
      core::smoothing::GaussianOptions o;
      o.sigma_ns = ns(m.sigma_s);
      o.max_future_ns = m.gaussian_lookahead_s < 0.0 ? -1 : ns(m.gaussian_lookahead_s);
      return core::smoothing::offline_gaussian_path(fn, clip.times, o).q;
    }
    case MethodSpec::Kind::kLearned: {
      std::optional<core::OutputOptions> output;
      if (m.soft_threshold >= 0.0) {
        output = core::OutputOptions{m.soft_threshold};
      }
      auto predictor =
          core::online::LearnedPredictor::load(m.weights, m.flow_mode == "sensor", output);
      if (m.warmup_steps >= 0) {
        predictor->set_warmup_steps(m.warmup_steps);
      }
      // Zeroed flow and a frame without a pair pass an empty flow: the network's flow input is
      // zeros (for a residual model too, not minus the rotation's flow).
      const std::size_t flow_floats =
          static_cast<std::size_t>(4) * predictor->flow_width() * predictor->flow_height();
      predictor->set_frame_camera(clip.camera, clip.seq.readout_ns);
      for (std::size_t k = 0; k < clip.times.size(); ++k) {
        std::span<const float> flow;
        const int f = clip.frame_index[k];
        if (predictor->uses_flow() && m.flow_mode == "full") {
          if (!clip.seq.has_flow(static_cast<std::size_t>(f))) {
            if (k != 0) {  // the first frame has no pair; dvs_run feeds no flow there too
              throw std::runtime_error(clip.name + ": no flow for frame " + std::to_string(f));
            }
          } else {
            flow = clip.seq.flows[static_cast<std::size_t>(f)];
            if (flow.size() != flow_floats) {
              throw std::runtime_error(clip.name + ": flow size differs from the model's (" +
                                       m.weights + ")");
            }
            if (k > 0 && clip.frame_index[k - 1] != f - 1) {
              throw std::runtime_error(clip.name + ": scored frames are not consecutive");
            }
          }
        }
        out.push_back(predictor->predict(real, clip.times[k], flow));
      }
      return out;
    }
  }
  return out;
}

Score score_path(const std::vector<core::Quat>& unlimited, const Clip& clip, double zoom) {
  Score s;
  s.zoom = zoom;
  const core::smoothing::CropLimit crop =
      core::smoothing::CropLimit::pinhole_window(clip.camera, zoom);
  core::smoothing::PosePath path;
  std::vector<core::Quat> limited, seen;
  long held = 0;
  const bool corrupted = !clip.true_real.empty();
  for (std::size_t k = 0; k < unlimited.size(); ++k) {
    core::Quat v = core::canonical(unlimited[k]);
    if (crop.active()) {
      const core::Quat lim = crop.limit(v, clip.real[k]);
      if (core::angle_between(lim, v) > 1e-12) {
        ++held;
      }
      v = lim;
    }
    limited.push_back(v);
    // The camera the viewer sees: the warp K·R(V)·R(M)⁻¹·K⁻¹ applied to pixels the true pose
    // formed.
    seen.push_back(corrupted ? core::canonical(core::training::viewed_camera(v, clip.real[k],
                                                                             clip.true_real[k]))
                             : v);
    path.push_back(clip.times[k], seen.back());
  }
  s.at_limit = static_cast<double>(held) / static_cast<double>(unlimited.size());
  s.jitter = core::smoothing::high_frequency_jitter(path, clip.camera);
  // The crop the warp needs: V against M, which is E against T.
  s.crop = core::smoothing::crop_needed(clip.real, limited, clip.camera);
  if (clip.truth) {
    const std::vector<core::Quat>& t = *clip.truth;
    double r2 = 0.0;
    for (std::size_t k = 1; k < seen.size(); ++k) {
      const double a = core::angle_between(seen[k] * core::conjugate(seen[k - 1]),
                                           t[k] * core::conjugate(t[k - 1])) *
                       kDeg;
      r2 += a * a;
    }
    s.residual_deg = std::sqrt(r2 / static_cast<double>(limited.size() - 1));
  }
  return s;
}

}  // namespace dvs::bench_rm
