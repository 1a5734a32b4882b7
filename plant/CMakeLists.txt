file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# SUNDIALS is private to the plant: integrator.hpp keeps its headers out (pimpl), so no layer above
# sees CVODE or ARKODE.
cranebench_library(cranebench_plant SOURCES ${sources}
                   PUBLIC_LIBS cranebench_core
                   PRIVATE_LIBS SUNDIALS::cvode SUNDIALS::arkode SUNDIALS::nvecserial)
