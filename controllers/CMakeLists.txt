file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
cranebench_library(cranebench_controllers SOURCES ${sources} PUBLIC_LIBS cranebench_core cranebench_plant)
