# The simulator: the closed loop (sampling, actuator, integration between samples), the sensors and
# the run recorder. It owns the integrator; the laws it calls know nothing of it.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
cranebench_library(cranebench_sim SOURCES ${sources} PUBLIC_LIBS cranebench_core cranebench_plant cranebench_controllers)
