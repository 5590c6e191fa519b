// The view's page: the template (view_page.html, compiled in) with the
// panels' JSON in place, "</" escaped so that no text of the data can close
// its script element.
#include <stdexcept>
#include <string>

#include "apps/view_scene.hpp"

namespace mechsynth::apps {

extern const char* const kViewPageTemplate;

std::string viewPage(const std::string& title, const std::vector<nlohmann::json>& panels) {
  std::string data = nlohmann::json{{"title", title}, {"panels", panels}}.dump();
  for (size_t at = data.find("</"); at != std::string::npos; at = data.find("</", at + 3)) data.replace(at, 2, "<\\/");
  std::string page = kViewPageTemplate;
  const size_t mark = page.find("__SCENE__");
  if (mark == std::string::npos) throw std::logic_error("the view's template has no __SCENE__");
  return page.replace(mark, 9, data);
}

}  // namespace mechsynth::apps
