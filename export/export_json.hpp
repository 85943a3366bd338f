#pragma once
// The neutral JSON document of an exported controller (schema "pdilc-controller-export",
// schema_version 2; every field, its type and unit: docs/export.md). Keys keep a fixed,
// readable order; every number is finite and written as the shortest decimal that reads back
// as the same double.
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "pdilc/export/exported_controller.hpp"

namespace pdilc {

constexpr const char* kExportSchema = "pdilc-controller-export";
constexpr int kExportSchemaVersion = 2;  // 2: PDILC's hybrid table, both grids

nlohmann::ordered_json export_json(const ExportedController& c);
// export_json(c) as text (2-space indent, trailing newline).
std::string export_json_text(const ExportedController& c);

}  // namespace pdilc
