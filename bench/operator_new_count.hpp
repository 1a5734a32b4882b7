// Counting replacement of the global operator new in cranebench_bench (operator_new_count.cpp; the
// array and nothrow forms of libstdc++ forward to it), so a benchmark can show that its timed loop
// does not allocate: read the count before and after the loop. malloc called from C code (CVODE,
// a law library) is not counted.
#pragma once

namespace cranebench::bench {

long OperatorNewCalls();

}  // namespace cranebench::bench
