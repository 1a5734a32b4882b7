/* broken: a law that fails on purpose, for the tests of crash isolation (a run of a plugin law in a
 * process of its own, `--isolate`, `--run-timeout`). The gain `mode` chooses how it fails, `at_s`
 * from when:
 *
 *   0  fine: u = 0 (the passive crane), OK every step
 *   1  a NaN force from t ≥ at_s
 *   2  a segmentation fault from t ≥ at_s (a write through a null pointer)
 *   3  abort() from t ≥ at_s
 *   4  an endless loop from t ≥ at_s
 *   5  CRANEBENCH_FAILED with a message from t ≥ at_s
 *
 * Everything it does until then is correct, so a test sees the failure at the sample it chose. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "cranebench/law.h"

enum { kModeFine = 0, kModeNan, kModeSegfault, kModeAbort, kModeEndlessLoop, kModeFailed };
enum { kMode = 0, kAt = 1, kGainCount = 2 };

static const cranebench_field kFields[] = {
    {.key = "mode",
     .unit = "-",
     .doc = "how it fails: 0 fine, 1 NaN force, 2 segfault, 3 abort(), 4 endless loop, 5 "
            "CRANEBENCH_FAILED",
     .shape = CRANEBENCH_SCALAR,
     .tunable = 0,
     .default_value = {0.0, 0.0},
     .minimum = 0.0,
     .maximum = 5.0,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
    {.key = "at_s",
     .unit = "s",
     .doc = "the time from which it fails",
     .shape = CRANEBENCH_SCALAR,
     .tunable = 0,
     .default_value = {0.5, 0.0},
     .minimum = 0.0,
     .maximum = HUGE_VAL,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
};

static const cranebench_signal kSignals[] = {
    {"steps", "-", "the steps taken so far, this one included", 1},
};

typedef struct memory {
  double steps;
} memory;

static int Init(const cranebench_init_args* args, void* raw_memory, char* message,
                size_t message_size) {
  (void)raw_memory;
  if (args->gain_count != kGainCount || args->gains[kMode] != floor(args->gains[kMode])) {
    if (message_size > 0) snprintf(message, message_size, "mode: must be a whole number 0-5");
    return CRANEBENCH_FAILED;
  }
  return CRANEBENCH_OK;
}

static int Step(void* raw_memory, const double* gains, const cranebench_measurement* measurement,
                const cranebench_reference* reference, cranebench_output* output) {
  memory* mem = (memory*)raw_memory;
  const int mode = (int)gains[kMode];
  (void)reference;
  mem->steps += 1.0;
  output->signals[0] = mem->steps;
  output->force_N[0] = output->force_N[1] = 0.0;
  if (mode == kModeFine || measurement->t_s < gains[kAt]) return CRANEBENCH_OK;
  switch (mode) {
    case kModeNan:
      output->force_N[0] = NAN;
      return CRANEBENCH_OK;
    case kModeSegfault: {
      /* volatile: the compiler may neither drop the write nor prove it undefined and remove the
       * path. */
      volatile double* volatile nowhere = NULL;
      *nowhere = 1.0;
      return CRANEBENCH_OK;
    }
    case kModeAbort:
      abort();
    case kModeEndlessLoop: {
      volatile unsigned long spin = 0;
      for (;;) ++spin;
    }
    default:
      if (output->message_size > 0) {
        snprintf(output->message, output->message_size, "broken: failed on purpose at t = %.6g s",
                 measurement->t_s);
      }
      return CRANEBENCH_FAILED;
  }
}

static const cranebench_law kLaw = {
    CRANEBENCH_LAW_SIZES,
    .name = "broken",
    .description =
        "a law that fails on purpose (NaN, segfault, abort, endless loop or an error), for the "
        "isolation tests",
    .fields = kFields,
    .field_count = sizeof kFields / sizeof kFields[0],
    .signals = kSignals,
    .signal_count = sizeof kSignals / sizeof kSignals[0],
    .memory_size = sizeof(memory),
    .init = Init,
    .step = Step,
};

CRANEBENCH_LAW_EXPORT const cranebench_law* cranebench_law_v1(void) {
  return &kLaw;
}
