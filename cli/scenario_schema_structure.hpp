// The hand-written parts of the schemas `cranebench schema` generates (cli/schema_command.cpp):
// JSON documents whose sections with a field table have empty "properties" for the generator to
// fill.
#pragma once

namespace cranebench {

const char* ScenarioSchemaStructure();  // cli/scenario_schema_structure.cpp
const char* TuneSchemaStructure();      // cli/tune_schema_structure.cpp
const char* TuneKeySchemaStructure();   // one member of a tune file's "keys"
const char* SweepSchemaStructure();     // cli/sweep_schema_structure.cpp

}  // namespace cranebench
