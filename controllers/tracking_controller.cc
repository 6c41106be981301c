#include "hytrack/controllers/tracking_controller.h"

#include <vector>

namespace hytrack {

void TrackingController::SwitchingFunctions(double, const State&, const State&, double*) const {}

bool TrackingController::SwitchingRates(double, const State&, const State&, const State&,
                                        const State&, double*) const {
  return false;
}

int TrackingController::ModeFromSigns(const int*) const { return 0; }

int TrackingController::NextMode(const int* signs, int /*current*/) const {
  return ModeFromSigns(signs);
}

bool TrackingController::Watches(int, const int*) const { return true; }

std::string TrackingController::ModeName(int mode) const {
  return std::string(1, static_cast<char>('a' + mode));
}

int TrackingController::SelectMode(double t, const State& r, const State& x) const {
  const int n = NumSwitchingFunctions();
  if (n == 0) return ModeFromSigns(nullptr);
  std::vector<double> s(n);
  std::vector<int> signs(n);
  SwitchingFunctions(t, r, x, s.data());
  for (int i = 0; i < n; ++i) signs[i] = s[i] >= 0.0 ? 1 : -1;
  return ModeFromSigns(signs.data());
}

}  // namespace hytrack
