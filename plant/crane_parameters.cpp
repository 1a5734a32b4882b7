#include "plant/crane_parameters.hpp"

namespace cranebench {

void CraneParameters::Validate() const {
  CheckFieldRanges(*this);
}

}  // namespace cranebench
