/* cranebench/law.h: the C interface of a cranebench control law (ABI version 1).
 *
 * A law is a shared library exporting one function, cranebench_law_v1, that returns a pointer to
 * a static description of the law: its name, its gain fields, the signals it traces, the size of
 * its per-run memory, and two functions, init and step. cranebench loads the library wherever a
 * controller name is accepted (a path, or a name found in <prefix>/lib/cranebench/laws or on
 * CRANEBENCH_LAW_PATH), reads the law's gains from the gain set under the law's name with the
 * same checks as its own gains, and runs, sweeps, tunes, checks and traces it like a built-in law.
 * docs/writing-a-law.md walks through writing one.
 *
 * The rules of the interface:
 *  - Plain C99; nothing here allocates, and the host never asks the law to allocate.
 *  - The host owns every buffer: the law's memory (memory_size bytes, aligned for any type and
 *    zeroed before init), the gains, the signal values and the message buffer.
 *  - init and step must be reentrant: the same law runs on several threads at once, each run with
 *    its own memory. Keep no state outside the memory.
 *  - Units are SI. Axes are (x, y): the trolley's two rails. The generalised coordinates are
 *    q = (x, y, delta, theta): trolley position (m) and the payload's two swing angles (rad).
 *  - A status other than CRANEBENCH_OK, or a non-finite force, ends the run as a failed run
 *    (recorded as data, the batch goes on) with the law's message as the reason.
 *
 * Versioning: the host checks abi_version and the struct sizes the law was compiled with
 * (CRANEBENCH_LAW_SIZES) and refuses a library built against another version of this header,
 * naming both. A new member is only ever added at the end of a struct, with a new ABI version. */
#ifndef CRANEBENCH_LAW_H
#define CRANEBENCH_LAW_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define CRANEBENCH_LAW_ABI_VERSION 1u

/* The symbol a law library exports (see CRANEBENCH_LAW_EXPORT). */
#define CRANEBENCH_LAW_ENTRY_NAME "cranebench_law_v1"

#if defined(_WIN32)
#define CRANEBENCH_LAW_EXPORT __declspec(dllexport)
#else
#define CRANEBENCH_LAW_EXPORT __attribute__((visibility("default")))
#endif

/* What init and step return. */
enum cranebench_status { CRANEBENCH_OK = 0, CRANEBENCH_FAILED = 1 };

/* The shape of a gain field: one number, or one per axis (x, y) written [x, y] in JSON. */
enum cranebench_shape { CRANEBENCH_SCALAR = 1, CRANEBENCH_PER_AXIS = 2 };

/* One gain field, a key of the law's section of a gain set. */
typedef struct cranebench_field {
  const char* key;  /* the JSON key, unit suffix included: "kp_N_per_m"; [A-Za-z0-9_], 1-64 chars */
  const char* unit; /* for documents: "N/m"; "-" for a pure number */
  const char* doc;  /* one line */
  uint32_t shape;   /* CRANEBENCH_SCALAR or CRANEBENCH_PER_AXIS */
  uint32_t tunable; /* 1: `cranebench tune` may vary it; 0: it may not */
  double default_value[2]; /* used when the gain set omits the key ([0] only for a scalar) */
  /* The accepted values: finite numbers in [minimum, maximum], either end strict when its flag is
   * 1. -HUGE_VAL / HUGE_VAL (math.h) for no bound. The defaults must lie in the range. */
  double minimum;
  double maximum;
  uint32_t minimum_exclusive;
  uint32_t maximum_exclusive;
} cranebench_field;

/* One traced signal: a dataset /runs/<scenario>/<law>/law_signals/<name> of shape (N, columns). */
typedef struct cranebench_signal {
  const char* name; /* [A-Za-z0-9_], 1-64 chars */
  const char* unit; /* the dataset's `units` attribute */
  const char* doc;  /* one line */
  uint32_t columns; /* 1-16; the values of one sample */
} cranebench_signal;

/* The crane the controller believes in: the scenario's `nominal` parameters. */
typedef struct cranebench_crane {
  double trolley_mass_kg;
  double payload_mass_kg;
  double rope_length_m;
  double crane_height_m;
  double gravity_mps2;
  double trolley_viscous_friction_Nspm;
  double trolley_coulomb_friction_N;
  double coulomb_smoothing_mps;
  double swing_damping_Nmsprad;
} cranebench_crane;

/* What init gets, once per run, before the first step. */
typedef struct cranebench_init_args {
  /* The gain values in the order of the law's fields: a scalar takes one slot, a per-axis field
   * two (x then y). gain_count is the number of slots. Valid until the run ends. */
  const double* gains;
  uint32_t gain_count;
  cranebench_crane nominal;
  double sample_period_s; /* T_s: step is called at t = 0, T_s, 2 T_s, ... (zero-order hold) */
  double force_limit_N;   /* the actuator's per-axis limit on |force|; HUGE_VAL when none */
} cranebench_init_args;

/* The ship's motion at the sample, as measured. */
typedef struct cranebench_ship {
  double roll_rad, roll_rate_radps, roll_acc_radps2;
  double pitch_rad, pitch_rate_radps, pitch_acc_radps2;
  double heave_m, heave_rate_mps, heave_acc_mps2;
} cranebench_ship;

/* The measurement at a sample instant (the sensors' noise, quantisation and delay applied). */
typedef struct cranebench_measurement {
  double t_s;
  double q[4];  /* x (m), y (m), delta (rad), theta (rad) */
  double qd[4]; /* their rates */
  cranebench_ship ship;
} cranebench_measurement;

/* The trolley reference at the sample, in the crane frame (mapped through the measured attitude),
 * and the inertial target it comes from. */
typedef struct cranebench_reference {
  double position_m[2];
  double velocity_mps[2];
  double acceleration_mps2[2];
  double inertial_m[2];
} cranebench_reference;

/* What step writes. The host sets force_N to NaN before each step (a law that writes no force
 * fails the run) and keeps the signal values between steps (zero before the first). */
typedef struct cranebench_output {
  double force_N[2]; /* the commanded force per axis, before the actuator limit */
  double* signals;   /* the declared signals' values, in declaration order, columns each */
  char* message;     /* on CRANEBENCH_FAILED: why, NUL-terminated, at most message_size bytes */
  size_t message_size;
} cranebench_output;

/* The description a law library returns. Fill the first line with CRANEBENCH_LAW_SIZES. */
typedef struct cranebench_law {
  uint32_t abi_version;      /* CRANEBENCH_LAW_ABI_VERSION */
  uint32_t law_size;         /* sizeof(cranebench_law) */
  uint32_t field_size;       /* sizeof(cranebench_field) */
  uint32_t signal_size;      /* sizeof(cranebench_signal) */
  uint32_t init_args_size;   /* sizeof(cranebench_init_args) */
  uint32_t measurement_size; /* sizeof(cranebench_measurement) */
  uint32_t reference_size;   /* sizeof(cranebench_reference) */
  uint32_t output_size;      /* sizeof(cranebench_output) */

  /* The law's name: its output group, its gain-set section, what --controllers takes.
   * [a-z0-9-], 1-64 chars, not a built-in law's. */
  const char* name;
  const char* description; /* one line, for `cranebench list` and the schemas */

  const cranebench_field* fields; /* field_count fields (may be 0) */
  uint32_t field_count;
  const cranebench_signal* signals; /* signal_count signals (may be 0) */
  uint32_t signal_count;
  size_t memory_size; /* bytes of per-run memory (may be 0; at most 1 MiB) */

  /* Once per run: check what the gains alone cannot (rules between fields), compute the law's
   * model-based gains from the nominal crane and T_s, and set up the memory. */
  int (*init)(const cranebench_init_args* args, void* memory, char* message, size_t message_size);
  /* Once per sample: the command for [t, t + T_s), the signals, and the memory's next value. */
  int (*step)(void* memory, const double* gains, const cranebench_measurement* measurement,
              const cranebench_reference* reference, cranebench_output* output);
} cranebench_law;

/* The first eight members of a cranebench_law: the version and the sizes of this header. */
#define CRANEBENCH_LAW_SIZES                                                                  \
  CRANEBENCH_LAW_ABI_VERSION, (uint32_t)sizeof(cranebench_law),                               \
      (uint32_t)sizeof(cranebench_field), (uint32_t)sizeof(cranebench_signal),                \
      (uint32_t)sizeof(cranebench_init_args), (uint32_t)sizeof(cranebench_measurement),       \
      (uint32_t)sizeof(cranebench_reference), (uint32_t)sizeof(cranebench_output)

/* The one function a law library exports: a pointer to its description, valid while the library
 * stays loaded (cranebench never unloads a law). */
CRANEBENCH_LAW_EXPORT const cranebench_law* cranebench_law_v1(void);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* CRANEBENCH_LAW_H */
