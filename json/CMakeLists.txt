# The JSON library below every reader: parsing with limits and line:column errors (json_text),
# `extends` and `--set` with provenance (json_document), the strict typed reader (json_reader).
# It knows no file format of the tool.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
cranebench_library(cranebench_json SOURCES ${sources}
  PUBLIC_LIBS cranebench_core nlohmann_json::nlohmann_json)
