#include "dvs/core/losses/losses.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dvs::core::losses {
namespace {

// q with w >= 0; *sign is the factor applied (the gradient passes through it).
Q4 canonical(const Q4& q, double* sign) {
  *sign = q[3] < 0.0 ? -1.0 : 1.0;
  return {q[0] * *sign, q[1] * *sign, q[2] * *sign, q[3] * *sign};
}

void set(Q4* out, const Q4& value) {
  if (out != nullptr) {
    *out = value;
  }
}

// MSE(a, b) over 4 components and its gradient with respect to a.
double mse(const Q4& a, const Q4& b, Q4* ga) {
  double s = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double d = a[i] - b[i];
    s += d * d;
    (*ga)[i] = d / 2.0;
  }
  return s / 4.0;
}

// x = K·M·K⁻¹·p (homogeneous), divided out and normalized by the frame size.
struct Projection {
  double m[3];  // M·K⁻¹·p
  double y[3];  // K⁻¹·p
  double u2;
  double out[2];
};

Projection project(const M3& M, const LossCamera& cam, double px, double py) {
  Projection r{};
  r.y[0] = (px - cam.cx) / cam.fx;
  r.y[1] = (py - cam.cy) / cam.fy;
  r.y[2] = 1.0;
  for (int i = 0; i < 3; ++i) {
    r.m[i] = M[3 * i] * r.y[0] + M[3 * i + 1] * r.y[1] + M[3 * i + 2] * r.y[2];
  }
  const double u0 = cam.fx * r.m[0] + cam.cx * r.m[2];
  const double u1 = cam.fy * r.m[1] + cam.cy * r.m[2];
  r.u2 = r.m[2];
  r.out[0] = u0 / r.u2 / cam.width;
  r.out[1] = u1 / r.u2 / cam.height;
  return r;
}

// Adds dL/dM given dL/d(out).
void project_backward(const Projection& r, const LossCamera& cam, double gox, double goy, M3* gM) {
  const double ga = gox / cam.width;
  const double gb = goy / cam.height;
  const double a = r.out[0] * cam.width;
  const double b = r.out[1] * cam.height;
  const double gu0 = ga / r.u2;
  const double gu1 = gb / r.u2;
  const double gu2 = -(ga * a + gb * b) / r.u2;
  const double gm[3] = {cam.fx * gu0, cam.fy * gu1, cam.cx * gu0 + cam.cy * gu1 + gu2};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      (*gM)[3 * i + j] += gm[i] * r.y[j];
    }
  }
}

// Distance outside [lo, hi] and its derivative.
double outside(double c, double lo, double hi, double* d) {
  if (c < lo) {
    *d = -1.0;
    return lo - c;
  }
  if (c > hi) {
    *d = 1.0;
    return c - hi;
  }
  *d = 0.0;
  return 0.0;
}

// Σ_{j=first..last} weight(j) · MSE(v, r_j), with its gradient w.r.t. Δq: the shared body of
// the follow and centring losses (a callable, so no per-step allocation).
template <typename Weight>
double weighted_mse_to_real(const Q4& dq, const StepPoses& p, int first, int last,
                            const Weight& weight, Q4* grad) {
  const Q4 v = qmul(dq, p.v_prev1);
  double s = 0.0;
  const Q4 vc = canonical(v, &s);
  double loss = 0.0;
  Q4 gvc{};
  for (int j = first; j <= last; ++j) {
    const double w = weight(j);
    Q4 g{};
    loss += w * mse(vc, p.r(j), &g);
    for (int i = 0; i < 4; ++i) {
      gvc[i] += w * g[i];
    }
  }
  if (grad != nullptr) {
    const Q4 gv{gvc[0] * s, gvc[1] * s, gvc[2] * s, gvc[3] * s};
    Q4 gdq{};
    qmul_backward(dq, p.v_prev1, gv, &gdq, nullptr);
    *grad = gdq;
  }
  return loss;
}

}  // namespace

double follow_loss(const Q4& dq, const StepPoses& p, Q4* grad, int half_window) {
  return weighted_mse_to_real(
      dq, p, -half_window, half_window, [](int) { return 1.0; }, grad);
}

double centring_loss(const Q4& dq, const StepPoses& p, Q4* grad, double sigma_steps) {
  if (!(sigma_steps > 0.0)) {
    throw std::invalid_argument("centring_loss: sigma must be positive");
  }
  const double inv_two_var = 0.5 / (sigma_steps * sigma_steps);
  double wsum = 0.0;
  for (int j = -p.past; j <= p.future(); ++j) {
    wsum += std::exp(-inv_two_var * j * j);
  }
  return weighted_mse_to_real(
      dq, p, -p.past, p.future(), [&](int j) { return std::exp(-inv_two_var * j * j) / wsum; },
      grad);
}

double angle_loss(const Q4& dq, const StepPoses& p, Q4* grad, double threshold_rad,
                  double sharpness) {
  const Q4 v = qmul(dq, p.v_prev1);
  const Q4 rc = qconj(p.r(0));
  const Q4 e = qmul(v, rc);  // v relative to r_0
  const double n = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
  const double aw = std::abs(e[3]);
  // atan2 form: a well-conditioned gradient at small angles, unlike acos.
  const double theta = 2.0 * std::atan2(n, aw);
  const double sig = 1.0 / (1.0 + std::exp(-sharpness * (theta - threshold_rad)));
  const double loss = theta * sig;
  if (grad != nullptr) {
    const double dl_dtheta = sig + theta * sharpness * sig * (1.0 - sig);
    const double den = n * n + aw * aw;
    Q4 ge{};
    if (n > 0.0 && den > 0.0) {
      const double dn = 2.0 * aw / den;
      for (int i = 0; i < 3; ++i) {
        ge[i] = dl_dtheta * dn * e[i] / n;
      }
      const double dw = -2.0 * n / den * (e[3] < 0.0 ? -1.0 : 1.0);
      ge[3] = dl_dtheta * dw;
    }
    Q4 gv{};
    qmul_backward(v, rc, ge, &gv, nullptr);
    Q4 gdq{};
    qmul_backward(dq, p.v_prev1, gv, &gdq, nullptr);
    *grad = gdq;
  }
  return loss;
}

double c1_smooth_loss(const Q4& dq, Q4* grad) {
  double s = 0.0;
  const Q4 dc = canonical(dq, &s);
  Q4 g{};
  const double loss = mse(dc, kIdentity, &g);
  set(grad, {g[0] * s, g[1] * s, g[2] * s, g[3] * s});
  return loss;
}

double c2_smooth_loss(const Q4& dq, const StepPoses& p, Q4* grad) {
  double st = 0.0;
  const Q4 target = canonical(qmul(p.v_prev1, qconj(p.v_prev2)), &st);
  double s = 0.0;
  const Q4 dc = canonical(dq, &s);
  Q4 g{};
  const double loss = mse(dc, target, &g);
  set(grad, {g[0] * s, g[1] * s, g[2] * s, g[3] * s});
  return loss;
}

double protrusion_loss(const Q4& dq, const StepPoses& p, const LossCamera& cam, Q4* grad,
                       const ProtrusionOptions& options) {
  if (options.steps.size() != options.weights.size() || options.steps.empty()) {
    throw std::invalid_argument("protrusion loss: steps and weights must be non-empty and match");
  }
  const int last = *std::max_element(options.steps.begin(), options.steps.end());
  if (last > p.future() || *std::min_element(options.steps.begin(), options.steps.end()) < 0) {
    throw std::invalid_argument("protrusion loss: step " + std::to_string(last) +
                                " is beyond the " + std::to_string(p.future()) +
                                " future real poses");
  }
  // v_s = Δq^s ⊗ v, v = Δq ⊗ v₋₁ (one Δq per step, i.e. Δq⊗Δq per two).
  std::vector<Q4> vs(static_cast<std::size_t>(last) + 1);
  vs[0] = qmul(dq, p.v_prev1);
  for (int s = 1; s <= last; ++s) {
    vs[static_cast<std::size_t>(s)] = qmul(dq, vs[static_cast<std::size_t>(s) - 1]);
  }
  std::vector<Q4> gvs(vs.size(), Q4{});
  const double lo = options.margin, hi = 1.0 - options.margin;
  const double corners[4][2] = {{options.inset, options.inset},
                                {1.0 - options.inset, options.inset},
                                {options.inset, 1.0 - options.inset},
                                {1.0 - options.inset, 1.0 - options.inset}};
  double loss = 0.0;
  for (std::size_t k = 0; k < options.steps.size(); ++k) {
    const int s = options.steps[k];
    const Q4& v = vs[static_cast<std::size_t>(s)];
    const M3 Rr = rotation(p.r(s));
    const M3 M = matmul(rotation(v), transpose(Rr));
    double best = -1.0;
    Projection best_proj{};
    double best_g[2] = {0.0, 0.0};
    for (const auto& c : corners) {
      const Projection pr = project(M, cam, c[0] * cam.width, c[1] * cam.height);
      double dx = 0.0, dy = 0.0;
      const double ox = outside(pr.out[0], lo, hi, &dx);
      const double oy = outside(pr.out[1], lo, hi, &dy);
      const double pen = ox * ox + oy * oy;
      if (pen > best) {
        best = pen;
        best_proj = pr;
        best_g[0] = 2.0 * ox * dx;
        best_g[1] = 2.0 * oy * dy;
      }
    }
    const double g = options.weights[k];
    loss += g * std::min(best, 1.0);
    if (grad != nullptr && best < 1.0 && best > 0.0) {
      M3 gM{};
      project_backward(best_proj, cam, g * best_g[0], g * best_g[1], &gM);
      rotation_backward(v, matmul(gM, Rr), &gvs[static_cast<std::size_t>(s)]);
    }
  }
  if (grad != nullptr) {
    Q4 gdq{};
    for (int s = last; s >= 1; --s) {
      qmul_backward(dq, vs[static_cast<std::size_t>(s) - 1], gvs[static_cast<std::size_t>(s)], &gdq,
                    &gvs[static_cast<std::size_t>(s) - 1]);
    }
    qmul_backward(dq, p.v_prev1, gvs[0], &gdq, nullptr);
    *grad = gdq;
  }
  return loss;
}

double flow_loss(const Q4& dq, const StepPoses& p, const FlowPair& pair, const LossCamera& cam,
                 Q4* grad) {
  if (pair.flow == nullptr || pair.w <= 0 || pair.h <= 0) {
    throw std::invalid_argument("flow loss: no flow");
  }
  const Q4 v = qmul(dq, p.v_prev1);
  const M3 Rr = rotation(p.r(0));
  const M3 Mk = matmul(rotation(v), transpose(Rr));
  const M3 Mp = matmul(rotation(pair.v_prev_frame), transpose(rotation(pair.r_prev_frame)));
  const std::size_t plane = static_cast<std::size_t>(pair.w) * static_cast<std::size_t>(pair.h);
  const float* fx = pair.flow;
  const float* fy = pair.flow + plane;
  const float* bx = pair.flow + 2 * plane;
  const float* by = pair.flow + 3 * plane;
  double sum[2] = {0.0, 0.0};
  long count[2] = {0, 0};
  M3 gM[2] = {M3{}, M3{}};
  auto inside = [](double a) { return a >= 0.0 && a <= 1.0; };
  for (int y = 0; y < pair.h; ++y) {
    for (int x = 0; x < pair.w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * pair.w + x;
      const double nx = (x + 0.5) / pair.w;
      const double ny = (y + 0.5) / pair.h;
      // Forward: pixel of k−1 moved into k.
      {
        const double mx = nx + fx[i], my = ny + fy[i];
        if (inside(mx) && inside(my)) {
          const Projection a = project(Mp, cam, nx * cam.width, ny * cam.height);
          const Projection b = project(Mk, cam, mx * cam.width, my * cam.height);
          const double dx = b.out[0] - a.out[0], dy = b.out[1] - a.out[1];
          sum[0] += dx * dx + dy * dy;
          ++count[0];
          if (grad != nullptr) {
            project_backward(b, cam, 2.0 * dx, 2.0 * dy, &gM[0]);
          }
        }
      }
      // Backward: pixel of k moved into k−1.
      {
        const double mx = nx + bx[i], my = ny + by[i];
        if (inside(mx) && inside(my)) {
          const Projection a = project(Mp, cam, mx * cam.width, my * cam.height);
          const Projection b = project(Mk, cam, nx * cam.width, ny * cam.height);
          const double dx = b.out[0] - a.out[0], dy = b.out[1] - a.out[1];
          sum[1] += dx * dx + dy * dy;
          ++count[1];
          if (grad != nullptr) {
            project_backward(b, cam, 2.0 * dx, 2.0 * dy, &gM[1]);
          }
        }
      }
    }
  }
  double total = 0.0;
  M3 g{};
  for (int d = 0; d < 2; ++d) {
    if (count[d] > 0) {
      total += sum[d] / static_cast<double>(count[d]);
      for (int k = 0; k < 9; ++k) {
        g[k] += gM[d][k] / static_cast<double>(count[d]);
      }
    }
  }
  if (grad != nullptr) {
    Q4 gdq{};
    if (total < 1.0) {
      Q4 gv{};
      rotation_backward(v, matmul(g, Rr), &gv);
      qmul_backward(dq, p.v_prev1, gv, &gdq, nullptr);
    }
    *grad = gdq;
  }
  return std::min(total, 1.0);
}

LossWeights LossWeights::stage(int stage) {
  LossWeights w;
  switch (stage) {
    case 1:
      w.follow = 10.0;
      w.angle = 1.0;
      w.c1 = 10.0;
      w.c2 = 200.0;
      break;
    case 2:
      w.c1 = 10.0;
      w.c2 = 200.0;
      w.protrusion = 2.0;
      break;
    case 3:
      w.c1 = 10.0;
      w.c2 = 200.0;
      w.protrusion = 2.0;
      w.flow = 0.1;
      break;
    default:
      throw std::invalid_argument("training stage must be 1, 2 or 3, got " + std::to_string(stage));
  }
  return w;
}

const char* loss_name(int term) {
  static constexpr const char* kNames[kLossTerms] = {"follow",     "angle", "c1",      "c2",
                                                     "protrusion", "flow",  "centring"};
  return term >= 0 && term < kLossTerms ? kNames[term] : "?";
}

StepLoss step_loss(const Q4& dq, const StepPoses& p, const LossCamera& cam,
                   const LossWeights& weights, const FlowPair* pair,
                   const ProtrusionOptions& protrusion) {
  StepLoss out;
  auto add = [&](int term, double weight, double value, const Q4& g) {
    out.terms[static_cast<std::size_t>(term)] = value;
    out.total += weight * value;
    for (int i = 0; i < 4; ++i) {
      out.grad[i] += weight * g[i];
    }
  };
  Q4 g{};
  if (weights.follow != 0.0) {
    add(kFollow, weights.follow, follow_loss(dq, p, &g), g);
  }
  if (weights.angle != 0.0) {
    add(kAngle, weights.angle, angle_loss(dq, p, &g), g);
  }
  if (weights.c1 != 0.0) {
    add(kC1, weights.c1, c1_smooth_loss(dq, &g), g);
  }
  if (weights.c2 != 0.0) {
    add(kC2, weights.c2, c2_smooth_loss(dq, p, &g), g);
  }
  if (weights.protrusion != 0.0) {
    add(kProtrusion, weights.protrusion, protrusion_loss(dq, p, cam, &g, protrusion), g);
  }
  if (weights.centring != 0.0) {
    add(kCentring, weights.centring, centring_loss(dq, p, &g, weights.centring_sigma), g);
  }
  if (weights.flow != 0.0 && pair != nullptr) {
    add(kFlow, weights.flow, flow_loss(dq, p, *pair, cam, &g), g);
  }
  return out;
}

}  // namespace dvs::core::losses
