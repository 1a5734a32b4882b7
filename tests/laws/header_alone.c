/* include/cranebench/law.h compiles alone, first and only include, as C99 and as C++20 with every
 * warning an error (tests/laws/CMakeLists.txt: the ctests law_header_c99 and law_header_cxx20),
 * and a description filled with CRANEBENCH_LAW_SIZES is a constant initializer in both. */
#include "cranebench/law.h"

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
  output->force_N[0] = output->force_N[1] = 0.0;
  return CRANEBENCH_OK;
}

static const cranebench_law kLaw = {
    CRANEBENCH_LAW_SIZES, "header-alone", "compiles", NULL, 0, NULL, 0, 0, Init, Step};

CRANEBENCH_LAW_EXPORT const cranebench_law* cranebench_law_v1(void) {
  return &kLaw;
}
