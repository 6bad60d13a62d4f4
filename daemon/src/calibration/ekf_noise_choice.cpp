#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "fit_text.hpp"
#include "fits.hpp"

namespace tcestd::daemon::calibration {

// The EKF-UI's noise, chosen on the calibration ticks against the torque reference (the
// choice tools/tune-ekf-noise makes on a tcsim drive, made here on the user's log): the
// configured input model, and the random walk of docs/torque.md over a grid of its T_f step
// q_T, the speed state's W and the front wheel's W (the value fitted from the residual among
// them). The choice is the smallest T_f error (AMSE, 5.32) among the candidates whose
// published sigma holds 60-76 % of the errors (a consistent sigma; the smallest error when
// none does); then sd_model_error_rel, the relative model error added to that sigma, the
// smallest of 0, 0.01, ... 0.2 that holds 68 % of them. Only the fitted ticks take part; the
// held-back validation judges the choice with the rest of the calibration.
bool choose_ekf_noise(const config::Config& cc, Drives& d, std::vector<FitResult>& fits) {
  struct Candidate {
    est::EkfInputModel model;
    double q_t, sd_v, sd_w;
    double rms = 0.0, cover = 0.0;
    std::size_t n = 0;
  };
  const est::EkfUiParams& e = cc.pipeline.ekf;
  std::vector<Candidate> cands{
      {e.input_model, e.process_sd_t_f_nm, e.process_sd_v_mps, e.process_sd_w_f_radps}};
  for (double q : {1.0, 2.0, 5.0, 10.0, 20.0})
    for (double sv : {0.0005, 0.002, 0.005})
      for (double sw : {0.003, 0.03, e.process_sd_w_f_radps})
        cands.push_back({est::EkfInputModel::kRandomWalk, q, sv, sw});
  std::vector<Row> rows;
  auto configured = [&](const Candidate& k) {
    config::Config t = cc;
    t.pipeline.ekf.input_model = k.model;
    t.pipeline.ekf.process_sd_t_f_nm = k.q_t;
    t.pipeline.ekf.process_sd_v_mps = k.sd_v;
    t.pipeline.ekf.process_sd_w_f_radps = k.sd_w;
    t.pipeline.ekf.sd_model_error_rel = 0.0;
    return t;
  };
  auto errors = [](const std::vector<Row>& rs, auto each) {
    for (const Row& r : rs)
      if (!r.held && r.scored && r.t_ok && r.t_f_ok) each(r, r.t_f - r.t_ref);
  };
  for (Candidate& k : cands) {
    if (!d.replay(configured(k), rows)) return false;
    double e2 = 0.0;
    std::size_t in = 0;
    errors(rows, [&](const Row& r, double err) {
      e2 += err * err;
      in += std::fabs(err) <= r.t_f_sd;
      ++k.n;
    });
    if (k.n) {
      k.rms = std::sqrt(e2 / double(k.n));
      k.cover = double(in) / double(k.n);
    }
  }
  const Candidate* best = nullptr;
  for (bool consistent : {true, false}) {
    for (const Candidate& k : cands)
      if (k.n && (!consistent || (k.cover >= 0.60 && k.cover <= 0.76)) &&
          (!best || k.rms < best->rms))
        best = &k;
    if (best) break;
  }
  if (!best) return true;  // no scored tick: the fits' noise stays
  if (!d.replay(configured(*best), rows)) return false;
  double rel = 0.0, cover = 0.0;
  for (int step = 0; step <= 20; ++step) {
    rel = 0.01 * step;
    std::size_t in = 0, n = 0;
    errors(rows, [&](const Row& r, double err) {
      in += std::fabs(err) <= std::hypot(r.t_f_sd, rel * r.t_f);
      ++n;
    });
    cover = n ? double(in) / double(n) : 0.0;
    if (cover >= 0.68) break;
  }
  const bool walk = best->model == est::EkfInputModel::kRandomWalk;
  const std::string how = fmt::format(
      "chosen on {} fitted ticks among {} candidates: T_f error {:.1f} N*m RMS, {:.0f} % of "
      "the errors within the sigma (the configured noise: {:.1f} N*m, {:.0f} %)",
      best->n, cands.size(), best->rms, 100.0 * best->cover, cands[0].rms, 100.0 * cands[0].cover);
  auto put = [&](const std::string& key, double v, const std::string& note,
                 const std::string& text = "") {
    auto f =
        std::find_if(fits.begin(), fits.end(), [&](const FitResult& x) { return x.key == key; });
    FitResult r{key, v, true, note, -1.0, text};
    if (f != fits.end())
      *f = r;
    else
      fits.push_back(r);
  };
  put("estimators.ekf_ui.input_model", walk ? 1.0 : 0.0, how,
      walk ? "random_walk" : "unknown_input");
  if (walk) put("estimators.ekf_ui.process_sd_t_f_nm", best->q_t, "with the input model");
  put("estimators.ekf_ui.process_sd_v_mps", best->sd_v, "with the input model");
  const auto fitted_w = std::find_if(fits.begin(), fits.end(), [](const FitResult& x) {
    return x.key == "estimators.ekf_ui.process_sd_w_f_radps";
  });
  const std::string w_note =
      fitted_w != fits.end() && fitted_w->fitted && fitted_w->value != best->sd_w
          ? fmt::format("with the input model (from the residual: {})", fmt_value(fitted_w->value))
          : std::string("with the input model");
  put("estimators.ekf_ui.process_sd_w_f_radps", best->sd_w, w_note);
  put("estimators.ekf_ui.sd_model_error_rel", rel,
      fmt::format("{:.0f} % of the fitted ticks' errors within the published sigma",
                  100.0 * cover));
  return true;
}

}  // namespace tcestd::daemon::calibration
