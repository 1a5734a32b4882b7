# lqr.so: discrete-time LQR on the linearised x-delta and y-theta channels (README.md).
#   lqr-design   the design (linearisation, zero-order-hold discretisation, integral action, the
#                Riccati equation by doubling and its checks): pure code on Eigen's fixed-size
#                matrices, a static library the law and tests/laws link
#   lqr          the law library, against include/cranebench/law.h alone
add_library(lqr-design STATIC lqr_design.cpp)
target_include_directories(lqr-design PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lqr-design PUBLIC Eigen3::Eigen)
# Linked into a MODULE whose one export is its entry: position-independent, nothing visible.
set_target_properties(lqr-design PROPERTIES POSITION_INDEPENDENT_CODE ON
                                            CXX_VISIBILITY_PRESET hidden
                                            VISIBILITY_INLINES_HIDDEN ON
                                            CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON
                                            CXX_EXTENSIONS OFF)
target_compile_options(lqr-design PRIVATE -Wall -Wextra -pedantic -Werror)

cranebench_shipped_law(lqr lqr.cpp)
target_link_libraries(lqr PRIVATE lqr-design)
