// Disturbances the plant and integrator tests build again and again.
#pragma once

#include "plant/disturbances.hpp"

namespace cranebench::test_support {

// One force pulse on the payload (inertial frame).
inline Disturbances OnePayloadPulse(double start_s, double duration_s, PulseShape shape,
                                    const Vec3& peak_N) {
  Disturbances d;
  PayloadForcePulse pulse;
  pulse.start_s = start_s;
  pulse.duration_s = duration_s;
  pulse.shape = shape;
  pulse.peak = peak_N;
  d.payload_pulses.push_back(pulse);
  return d;
}

}  // namespace cranebench::test_support
