// The hand-written part of the scenario schema: a JSON document whose sections with a field table
// have empty "properties" for cli/schema_command.cpp to fill.
#pragma once

namespace cranebench {

const char* ScenarioSchemaStructure();

}  // namespace cranebench
