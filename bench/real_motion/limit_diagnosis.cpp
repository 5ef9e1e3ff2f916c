// dvs_limit_diagnosis: where a stabilizer's virtual camera meets the crop limit (issue 30 item 1).
// For each method's dvs_run --path-csv it measures, per axis, the virtual camera's offset from the
// real one against that axis's room in the crop (the pinhole window at --zoom, as dvs_run limits
// it), how often the limit binds, the high-frequency step the output keeps, and how far the path
// lags behind the true intended path of a dvs_synth clip; and it plots real, virtual, intended and
// the limit band per axis, marking the frames at the limit.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dvs/core/io/output_file.hpp"
#include "dvs/core/smoothing/camera_path_csv.hpp"
#include "dvs/core/smoothing/crop_limit.hpp"
#include "dvs/core/smoothing/pose_path.hpp"
#include "dvs/tools/cli.hpp"
#include "dvs/video/path_plot.hpp"

using namespace dvs;
using core::Quat;
using core::smoothing::rotation_exp;
using core::smoothing::rotation_log;

namespace {

constexpr const char* kHelp =
    R"(usage: dvs_limit_diagnosis --method LABEL=PATH.csv ... --width W --height H --focal F
         [--zoom Z] [--intended CSV --camera CSV] [--plot-prefix P] [--summary FILE]

Per method (dvs_run --path-csv) and axis (x tilt, y pan, z roll): the room the crop leaves for a
pure turn about that axis at --zoom (the pinhole window dvs_run limits with); the RMS and mean of
the virtual camera's offset from the real one (log(virtual * real^-1), camera axes) and the RMS
over the room; the share of frames at the limit (the offset does not fit in 97 % of the room
along its own direction); the share where training's protrusion loss would be above zero (its
default corners, inset 8 %, outside the band 4 % from the frame's edges, at this camera); the
RMS of the high-frequency frame-to-frame step of the virtual path (the step minus its Gaussian
low-pass, sigma 0.25 s, 0.5 s at either end not scored); with --intended (dvs_synth's
intended_per_frame.csv) the RMS offset from the true intended path, the delay, 0..1 s, that best
aligns the virtual path with it, and a row for the intended path itself (as if it were a
method). Prints a Markdown table (also to --summary) and writes P_LABEL.png per method.

  --method LABEL=CSV    a dvs_run --path-csv, repeatable
  --width W --height H  the input frame size
  --focal F             the focal length in pixels
  --zoom Z              the virtual camera's crop, > 1 (1.15: kept FOV 0.87)
  --intended CSV        the true intended path, t_ns,qx,qy,qz,qw at the frames' centre times
  --camera CSV          with --intended: the true real camera (dvs_synth's camera.csv), to put
                        the intended path in dvs_run's world frame
  --plot-prefix P       write P_LABEL.png per method
  --summary FILE        also write the table here
  --title T             the plots' title (the clip's name)
)";

constexpr double kDeg = 180.0 / M_PI;
constexpr double kRoomFraction = 0.97;
constexpr const char* kTruthLabel = "intended (truth)";

struct Method {
  std::string label;
  core::smoothing::CameraPathCsv path;
};

// The largest turn about one camera axis that keeps the crop window inside the frame.
double axis_room(const core::smoothing::CropLimit& limit, int axis) {
  double lo = 0.0, hi = M_PI / 2;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    v[axis] = mid;
    (limit.fits(rotation_exp(v), Quat::identity()) ? lo : hi) = mid;
  }
  return lo;
}

// Whether training's protrusion loss (losses.hpp, ProtrusionOptions' defaults: the corners
// inset 8 % of the frame must stay within 4 % of its edges) is above zero for this pose pair,
// at step 0: the corners seen through the virtual camera, mapped into the real frame.
bool protrusion_active(const Quat& virt, const Quat& real, const core::Intrinsics& k) {
  constexpr double kInset = 0.08, kMargin = 0.04;
  const Eigen::Matrix3d m =
      core::to_rotation_matrix(virt) * core::to_rotation_matrix(real).transpose();
  for (const double cx : {kInset, 1.0 - kInset}) {
    for (const double cy : {kInset, 1.0 - kInset}) {
      const Eigen::Vector3d ray((cx * k.width - k.cx) / k.fx, (cy * k.height - k.cy) / k.fy, 1.0);
      const Eigen::Vector3d r = m * ray;
      const double u = (k.fx * r[0] / r[2] + k.cx) / k.width;
      const double v = (k.fy * r[1] / r[2] + k.cy) / k.height;
      if (r[2] <= 0.0 || u < kMargin || u > 1.0 - kMargin || v < kMargin || v > 1.0 - kMargin) {
        return true;
      }
    }
  }
  return false;
}

// Per-axis RMS of ω_k − G_σ * ω_k, ω_k = log(q_k ⊗ q_{k−1}*) (path_quality.hpp's definition).
Eigen::Vector3d hf_step_rms(const core::smoothing::PosePath& p, double sigma_s, double edge_s) {
  const std::size_t n = p.size();
  std::vector<Eigen::Vector3d> w(n, Eigen::Vector3d::Zero());
  std::vector<double> t(n, 0.0);
  for (std::size_t k = 1; k < n; ++k) {
    w[k] = rotation_log(p.q[k] * core::conjugate(p.q[k - 1]));
    t[k] = 0.5e-9 * static_cast<double>(p.t_ns[k] + p.t_ns[k - 1]);
  }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  long count = 0;
  for (std::size_t k = 1; k < n; ++k) {
    if (t[k] - t[1] < edge_s || t[n - 1] - t[k] < edge_s) {
      continue;
    }
    Eigen::Vector3d low = Eigen::Vector3d::Zero();
    double wsum = 0.0;
    for (std::size_t j = 1; j < n; ++j) {
      const double d = (t[j] - t[k]) / sigma_s;
      if (std::abs(d) > 4.0) {
        continue;
      }
      const double g = std::exp(-0.5 * d * d);
      low += g * w[j];
      wsum += g;
    }
    const Eigen::Vector3d hf = w[k] - low / wsum;
    sum += hf.cwiseProduct(hf);
    ++count;
  }
  if (count == 0) {
    throw std::invalid_argument("the path is too short to score its high-frequency step");
  }
  return (sum / static_cast<double>(count)).cwiseSqrt();
}

// The intended pose at time t (nearest sample; the file has one per frame centre).
const Quat& nearest(const core::smoothing::PosePath& p, core::TimeNs t) {
  const auto it = std::lower_bound(p.t_ns.begin(), p.t_ns.end(), t);
  std::size_t i = static_cast<std::size_t>(it - p.t_ns.begin());
  if (i == p.size() || (i > 0 && t - p.t_ns[i - 1] < p.t_ns[i] - t)) {
    --i;
  }
  return p.q[i];
}

std::string fmt(double v, int decimals = 2) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string triple(const Eigen::Vector3d& v, int decimals = 2) {
  return fmt(v[0], decimals) + " / " + fmt(v[1], decimals) + " / " + fmt(v[2], decimals);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app;
  dvs::tools::configure(app, "dvs_limit_diagnosis", kHelp);
  std::vector<std::string> method_args;
  int width = 0, height = 0;
  double focal = 0.0, zoom = 1.15;
  std::string intended_csv, camera_csv, plot_prefix, summary, title = "clip";
  app.add_option("--method", method_args, "LABEL=CSV")->required();
  app.add_option("--width", width, "frame width")->required()->check(CLI::Range(16, 16384));
  app.add_option("--height", height, "frame height")->required()->check(CLI::Range(16, 16384));
  app.add_option("--focal", focal, "focal length, px")
      ->required()
      ->check(dvs::tools::number_in(1.0, 1e6));
  app.add_option("--zoom", zoom, "crop")->check(dvs::tools::number_in(1.0001, 4.0));
  app.add_option("--intended", intended_csv, "true intended path")->check(CLI::ExistingFile);
  app.add_option("--camera", camera_csv, "true real camera")->check(CLI::ExistingFile);
  app.add_option("--plot-prefix", plot_prefix, "plot file prefix");
  app.add_option("--summary", summary, "table file");
  app.add_option("--title", title, "plot title");
  if (const auto status = dvs::tools::parse(app, argc, argv)) {
    return *status;
  }
  try {
    std::vector<Method> methods;
    for (const std::string& m : method_args) {
      const auto eq = m.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == m.size()) {
        std::cerr << "dvs_limit_diagnosis: --method " << m << ": expected LABEL=PATH.csv\n";
        return 2;
      }
      methods.push_back({m.substr(0, eq), core::smoothing::read_camera_path_csv(m.substr(eq + 1))});
    }
    core::Intrinsics k;
    k.fx = k.fy = focal;
    k.cx = 0.5 * width;
    k.cy = 0.5 * height;
    k.width = width;
    k.height = height;
    const core::smoothing::CropLimit limit = core::smoothing::CropLimit::pinhole_window(k, zoom);
    const Eigen::Vector3d room(axis_room(limit, 0), axis_room(limit, 1), axis_room(limit, 2));
    core::smoothing::PosePath intended, camera;
    if (!intended_csv.empty()) {
      if (camera_csv.empty()) {
        std::cerr << "dvs_limit_diagnosis: --intended needs --camera (dvs_synth's camera.csv)\n";
        return 2;
      }
      intended = core::smoothing::read_path_any(intended_csv);
      camera = core::smoothing::read_path_any(camera_csv);
    }

    // dvs_run's world frame and dvs_synth's differ by a constant change of world,
    // q_run = q_synth ⊗ A: A from the real camera at the first frame, which both share up to the
    // gyro's noise. The truth is then scored like a method, at the first method's frames.
    core::smoothing::PosePath aligned = intended;
    if (!intended.q.empty()) {
      const auto& real0 = methods.front().path.real;
      const Quat a = core::conjugate(nearest(camera, real0.t_ns.front())) * real0.q.front();
      for (Quat& q : aligned.q) {
        q = core::normalized(q * a);
      }
      Method truth{kTruthLabel, methods.front().path};
      for (std::size_t i = 0; i < real0.size(); ++i) {
        truth.path.virtual_path.q[i] = nearest(aligned, real0.t_ns[i]);
      }
      methods.push_back(std::move(truth));
    }
    std::ostringstream table;
    table << "Room per axis (x / y / z) at zoom " << fmt(zoom, 3) << ": " << triple(room * kDeg)
          << " deg; least over all axes " << fmt(limit.least_angle() * kDeg) << " deg.\n\n";
    table << "| method | RMS offset deg | RMS offset / room | mean offset deg | at limit % | "
             "protrusion loss on % | HF step RMS deg | RMS from intended deg | best lag ms |\n"
          << "|---|---|---|---|---|---|---|---|---|\n";
    for (const Method& m : methods) {
      const auto& real = m.path.real;
      const auto& virt = m.path.virtual_path;
      const std::size_t n = real.size();
      Eigen::Vector3d sq = Eigen::Vector3d::Zero(), mean = Eigen::Vector3d::Zero();
      std::vector<bool> at_limit(n, false);
      long at = 0, protruding = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d d = rotation_log(virt.q[i] * core::conjugate(real.q[i]));
        sq += d.cwiseProduct(d);
        mean += d;
        at_limit[i] = !limit.fits(virt.q[i], real.q[i], kRoomFraction);
        at += at_limit[i] ? 1 : 0;
        protruding += protrusion_active(virt.q[i], real.q[i], k) ? 1 : 0;
      }
      const Eigen::Vector3d rms = (sq / static_cast<double>(n)).cwiseSqrt();
      mean /= static_cast<double>(n);
      const Eigen::Vector3d hf = hf_step_rms(virt, 0.25, 0.5);
      std::string from_intended = "", lag = "";
      if (!intended.q.empty()) {
        Eigen::Vector3d isq = Eigen::Vector3d::Zero();
        double best = 1e300;
        int best_ms = 0;
        for (int lag_ms = 0; lag_ms <= 1000; lag_ms += 10) {
          double s = 0.0;
          long c = 0;
          for (std::size_t i = 0; i < n; ++i) {
            const core::TimeNs t = virt.t_ns[i] - static_cast<core::TimeNs>(lag_ms) * 1000000;
            if (t < intended.t_ns.front() - 20000000) {
              continue;
            }
            const Eigen::Vector3d d =
                rotation_log(virt.q[i] * core::conjugate(nearest(aligned, t)));
            s += d.squaredNorm();
            ++c;
            if (lag_ms == 0) {
              isq += d.cwiseProduct(d);
            }
          }
          if (c > 0 && s / c < best) {
            best = s / c;
            best_ms = lag_ms;
          }
        }
        from_intended = triple((isq / static_cast<double>(n)).cwiseSqrt() * kDeg);
        lag = std::to_string(best_ms);
      }
      table << "| " << m.label << " | " << triple(rms * kDeg) << " | "
            << triple(rms.cwiseQuotient(room)) << " | " << triple(mean * kDeg) << " | "
            << fmt(100.0 * static_cast<double>(at) / static_cast<double>(n), 1) << " | "
            << fmt(100.0 * static_cast<double>(protruding) / static_cast<double>(n), 1) << " | "
            << triple(hf * kDeg, 3) << " | " << from_intended << " | " << lag << " |\n";

      if (!plot_prefix.empty() && m.label != kTruthLabel) {
        const core::Quat ref = real.q.front();
        const core::TimeNs t0 = real.t_ns.front();
        std::vector<video::PlotSeries> series;
        series.push_back(video::path_series(real, ref, t0, "real", cv::Scalar(40, 40, 220)));
        if (!intended.q.empty()) {
          series.push_back(
              video::path_series(aligned, ref, t0, "intended (truth)", cv::Scalar(60, 160, 60)));
        }
        series.push_back(video::path_series(virt, ref, t0, m.label, cv::Scalar(200, 90, 20)));
        video::PlotSeries hi{"crop limit", cv::Scalar(150, 150, 150), {}, {}};
        video::PlotSeries lo{"", hi.color, {}, {}};
        for (std::size_t i = 0; i < n; ++i) {
          hi.t_s.push_back(series[0].t_s[i]);
          lo.t_s.push_back(series[0].t_s[i]);
          hi.values.push_back(series[0].values[i] + room * kDeg);
          lo.values.push_back(series[0].values[i] - room * kDeg);
        }
        series.push_back(hi);
        series.push_back(lo);
        // The frames at the limit: one short series per run, on the virtual path.
        const video::PlotSeries v = series[intended.q.empty() ? 1 : 2];  // a copy: series grows
        bool first = true;
        for (std::size_t i = 0; i < n;) {
          if (!at_limit[i]) {
            ++i;
            continue;
          }
          video::PlotSeries run{first ? "at the limit" : "", cv::Scalar(0, 200, 255), {}, {}};
          first = false;
          const std::size_t from = i > 0 ? i - 1 : i;
          while (i < n && at_limit[i]) {
            ++i;
          }
          for (std::size_t j = from; j < std::min(n, i + 1); ++j) {
            run.t_s.push_back(v.t_s[j]);
            run.values.push_back(v.values[j]);
          }
          series.push_back(run);
        }
        const std::string file = plot_prefix + "_" + m.label + ".png";
        const cv::Mat img = video::plot_series(
            series, title + ", " + m.label + ", zoom " + fmt(zoom, 2), "deg", {1400, 900});
        // The script rewrites its own outputs on every run.
        video::write_plot_png(file, img, core::Overwrite::kYes);
      }
    }
    std::cout << table.str();
    if (!summary.empty()) {
      core::write_file_safely(summary, table.str(), core::Overwrite::kYes);
    }
  } catch (const std::exception& e) {
    std::cerr << "dvs_limit_diagnosis: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
