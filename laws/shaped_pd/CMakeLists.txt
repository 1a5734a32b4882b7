# shaped-pd.so: an input-shaped trolley reference tracked by a PD loop (README.md).
#   shaped-pd-design   the shapers, their residual vibration, the pendulum's mode and the sampled
#                      realisation (shaper.cpp): pure code, a static library that the law and
#                      tests/laws link; position-independent for the .so, hidden so that the law
#                      still exports cranebench_law_v1 alone
#   shaped-pd          the law (shaped_pd.cpp), against include/cranebench/law.h
add_library(shaped-pd-design STATIC shaper.cpp)
target_include_directories(shaped-pd-design PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(shaped-pd-design PROPERTIES POSITION_INDEPENDENT_CODE ON
                                                  CXX_VISIBILITY_PRESET hidden
                                                  VISIBILITY_INLINES_HIDDEN ON
                                                  CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON
                                                  CXX_EXTENSIONS OFF)
target_compile_options(shaped-pd-design PRIVATE -Wall -Wextra -pedantic -Werror)

cranebench_shipped_law(shaped-pd shaped_pd.cpp)
target_link_libraries(shaped-pd PRIVATE shaped-pd-design)
