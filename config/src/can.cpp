#include <algorithm>

#include "sections.hpp"

namespace tcestd::config::detail {

void parse_can(MapView& can_view, Config& c) {
  const Ctx& ctx = can_view.ctx();
  const YAML::Node ifs = can_view.take("interfaces");
  if (ifs && ifs.IsSequence() && ifs.size() > 0) {
    std::vector<YAML::Mark> marks;  // of c.interfaces, for the second of a pair
    std::size_t i = 0;
    for (const auto& n : ifs) {
      std::string name;
      const std::string where = "can.interfaces[" + std::to_string(i++) + "]";
      if (!interface_name(ctx, n, where, name)) continue;
      const auto first = std::find(c.interfaces.begin(), c.interfaces.end(), name);
      if (first != c.interfaces.end()) {
        const YAML::Mark& m = marks[static_cast<std::size_t>(first - c.interfaces.begin())];
        ctx.error(n.Mark(), "interface '" + name + "' is listed twice in 'can.interfaces' " +
                                "(first at line " + std::to_string(ctx.line_in_file(m) + 1) +
                                ", column " + std::to_string(m.column + 1) + ")");
        continue;
      }
      c.interfaces.push_back(name);
      marks.push_back(n.Mark());
    }
  } else {
    ctx.error(ifs ? ifs.Mark() : can_view.mark(),
              "expected 'can.interfaces' as a non-empty list of interface names");
  }
  boolean(can_view, "fd", c.can_fd);
  can_view.finish();
}

}  // namespace tcestd::config::detail
