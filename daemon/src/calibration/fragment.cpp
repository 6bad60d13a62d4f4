#include "fragment.hpp"

#include <fmt/format.h>

#include <map>
#include <vector>

#include "fit_text.hpp"

namespace tcestd::daemon::calibration {

std::string calibration_fragment(const CalibrateOptions& opt, const CalibrateReport& out) {
  std::string frag = fmt::format("# tcestd calibrate: {} log(s), {} ticks, {:.1f} s of data\n",
                                 opt.logs.size(), out.ticks, out.span_s);
  if (out.speed_ref_over_wheel_speed > 0.0)
    frag += fmt::format("# {} reads {:+.2f} % against the mean wheel speed the car sends\n",
                        opt.speed_ref, 100.0 * (out.speed_ref_over_wheel_speed - 1.0));
  if (!out.validation.note.empty()) frag += "# held-back validation: " + out.validation.note + "\n";
  if (!out.validation.speed.empty()) frag += "# held-back speed: " + out.validation.speed + "\n";
  std::map<std::string, std::vector<const FitResult*>> sections;
  for (const FitResult& f : out.fits) {
    if (!f.fitted) continue;
    sections[f.key.substr(0, f.key.rfind('.'))].push_back(&f);
  }
  std::vector<std::string> open;  // the section path written last (sections come sorted)
  for (const auto& [section, fits] : sections) {
    std::vector<std::string> path;
    for (std::size_t pos = 0;;) {
      const std::size_t dot = section.find('.', pos);
      path.push_back(section.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos));
      if (dot == std::string::npos) break;
      pos = dot + 1;
    }
    std::size_t same = 0;
    while (same < path.size() && same < open.size() && path[same] == open[same]) ++same;
    std::string indent(2 * same, ' ');
    for (std::size_t i = same; i < path.size(); ++i) {
      frag += indent + path[i] + ":\n";
      indent += "  ";
    }
    open = path;
    for (const FitResult* f : fits)
      frag += indent + f->key.substr(f->key.rfind('.') + 1) + ": " +
              (f->text.empty() ? fmt_value(f->value) : f->text) + "   # " + f->note + "\n";
  }
  for (const FitResult& f : out.fits)
    if (!f.fitted) frag += "# not fitted: " + f.key + ": " + f.note + "\n";
  return frag;
}

}  // namespace tcestd::daemon::calibration
