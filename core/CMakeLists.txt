file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
cranebench_library(cranebench_core SOURCES ${sources} PUBLIC_LIBS Eigen3::Eigen Threads::Threads
                   DEFINITIONS CRANEBENCH_VERSION="${PROJECT_VERSION}")
