#include "hytrack/controllers/tracking_law.h"

#include <vector>

namespace hytrack {

int TrackingLaw::SelectMode(const LawInput& in) const {
  const int k = NumSwitchingFunctions();
  if (k == 0) return NextMode(nullptr, -1);
  std::vector<double> s(static_cast<std::size_t>(k));
  std::vector<int> signs(s.size());
  SwitchingFunctions(in, s.data());
  for (std::size_t i = 0; i < s.size(); ++i) signs[i] = s[i] >= 0.0 ? 1 : -1;
  return NextMode(signs.data(), -1);
}

}  // namespace hytrack
