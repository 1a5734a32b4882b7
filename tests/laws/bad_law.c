/* Law libraries the loader must refuse (controllers/plugin_law.cpp), one per BAD_LAW_* macro:
 * tests/harness/test_plugin_laws.cpp loads each and checks the reason. Without a macro it is a
 * well-formed law named "bad-law-ok" that commands no force. */
#include <math.h>
#include <stddef.h>

#include "cranebench/law.h"

static const cranebench_field kFields[] = {
    {"gain_N", "N", "a gain", CRANEBENCH_SCALAR, 1, {1.0, 0.0}, 0.0, HUGE_VAL, 1, 0},
#if defined(BAD_LAW_DEFAULT)
    {"other_N", "N", "a gain whose default is out of its range", CRANEBENCH_SCALAR, 1, {-1.0, 0.0},
     0.0, HUGE_VAL, 0, 0},
#elif defined(BAD_LAW_TWICE)
    {"gain_N", "N", "the same key again", CRANEBENCH_SCALAR, 1, {1.0, 0.0}, 0.0, HUGE_VAL, 0, 0},
#endif
};

static int Init(const cranebench_init_args* args, void* memory, char* message,
                size_t message_size) {
  (void)args;
  (void)memory;
  (void)message;
  (void)message_size;
  return CRANEBENCH_OK;
}

static int Step(void* memory, const double* gains, const cranebench_measurement* measurement,
                const cranebench_reference* reference, cranebench_output* output) {
  (void)memory;
  (void)gains;
  (void)measurement;
  (void)reference;
  output->force_N[0] = 0.0;
  output->force_N[1] = 0.0;
  return CRANEBENCH_OK;
}

#if defined(BAD_LAW_ABI)
#define NAME "bad-law-abi"
#elif defined(BAD_LAW_SIZE)
#define NAME "bad-law-size"
#elif defined(BAD_LAW_BUILTIN_NAME)
#define NAME "ngo-hong-smc"
#elif defined(BAD_LAW_UPPER_NAME)
#define NAME "Bad-Law"
#elif defined(BAD_LAW_DEFAULT)
#define NAME "bad-law-default"
#elif defined(BAD_LAW_TWICE)
#define NAME "bad-law-twice"
#else
#define NAME "bad-law-ok"
#endif

static const cranebench_law kLaw = {
#if defined(BAD_LAW_ABI)
    CRANEBENCH_LAW_ABI_VERSION + 1, (uint32_t)sizeof(cranebench_law),
    (uint32_t)sizeof(cranebench_field), (uint32_t)sizeof(cranebench_signal),
    (uint32_t)sizeof(cranebench_init_args), (uint32_t)sizeof(cranebench_measurement),
    (uint32_t)sizeof(cranebench_reference), (uint32_t)sizeof(cranebench_output),
#elif defined(BAD_LAW_SIZE)
    CRANEBENCH_LAW_ABI_VERSION, (uint32_t)sizeof(cranebench_law),
    (uint32_t)sizeof(cranebench_field), (uint32_t)sizeof(cranebench_signal),
    (uint32_t)sizeof(cranebench_init_args), (uint32_t)sizeof(cranebench_measurement) - 8,
    (uint32_t)sizeof(cranebench_reference), (uint32_t)sizeof(cranebench_output),
#else
    CRANEBENCH_LAW_SIZES,
#endif
    NAME,
    "a law the loader must refuse",
    kFields,
    sizeof kFields / sizeof kFields[0],
    NULL,
    0,
    0,
    Init,
    Step};

#if !defined(BAD_LAW_NO_ENTRY)
const cranebench_law* cranebench_law_v1(void) {
  return &kLaw;
}
#else
/* No entry: a shared library that is not a law. */
CRANEBENCH_LAW_EXPORT const cranebench_law* not_the_entry(void);
const cranebench_law* not_the_entry(void) {
  return &kLaw;
}
#endif
