// What the batch tests share (tests/harness): shipped scenarios renamed for a batch, and the trace
// datasets of one run read back with the plain HDF5 C API (the test binary links HDF5).
//
//   const Scenario sc = ShippedAs("c1-waves", "short", {"/simulation/duration_s=1"});
//   const auto traces = ReadRunTraces(result.traces_file, "/runs/short/passive");
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "output/detail/hdf5_handles.hpp"
#include "output/hdf5_errors.hpp"
#include "scenarios/reader/scenario.hpp"
#include "scenarios/reader/shipped_data.hpp"
#include "sim/run_recorder.hpp"

namespace cranebench::test_support {

// A shipped scenario with overrides, renamed (names must be unique within a batch).
inline Scenario ShippedAs(const std::string& shipped, const std::string& name,
                          const std::vector<std::string>& sets) {
  Scenario sc = LoadScenario(ShippedDataDir() / (shipped + ".json"), sets);
  sc.name = name;
  return sc;
}

// The values of one dataset (empty, with a test failure, when it is missing).
inline std::vector<double> ReadDataset(const std::filesystem::path& file, const std::string& path) {
  DisableHdf5ErrorPrinting();
  H5FileId f(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  H5DatasetId d(f.valid() ? H5Dopen2(f.get(), path.c_str(), H5P_DEFAULT) : -1);
  EXPECT_TRUE(d.valid()) << file << ": " << path;
  if (!d.valid()) return {};
  H5DataspaceId space(H5Dget_space(d.get()));
  std::vector<double> values(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())));
  if (!values.empty()) {
    EXPECT_GE(H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  }
  return values;
}

// A variable-length string attribute of an object ("" with a test failure when it is missing).
inline std::string ReadStringAttribute(const std::filesystem::path& file, const std::string& object,
                                       const std::string& name) {
  DisableHdf5ErrorPrinting();
  H5FileId f(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  const hid_t a =
      f.valid() ? H5Aopen_by_name(f.get(), object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT)
                : -1;
  EXPECT_GE(a, 0) << object << " @" << name;
  if (a < 0) return "";
  const hid_t type = H5Aget_type(a);
  std::string out;
  if (H5Tis_variable_str(type) > 0) {
    char* text = nullptr;
    const hid_t memtype = H5Tget_native_type(type, H5T_DIR_ASCEND);
    if (H5Aread(a, memtype, &text) >= 0 && text != nullptr) out = text;
    H5free_memory(text);
    H5Tclose(memtype);
  } else {
    out.resize(H5Tget_size(type));
    H5Aread(a, type, out.data());
    out = out.c_str();
  }
  H5Tclose(type);
  H5Aclose(a);
  return out;
}

// The values of every trace dataset of one run (TraceDatasets() order).
inline std::vector<std::vector<double>> ReadRunTraces(const std::filesystem::path& file,
                                                      const std::string& group) {
  DisableHdf5ErrorPrinting();
  H5FileId f(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  EXPECT_TRUE(f.valid()) << file;
  std::vector<std::vector<double>> out;
  if (!f.valid()) return out;
  for (const TraceDatasetSpec& spec : TraceDatasets()) {
    H5DatasetId d(H5Dopen2(f.get(), (group + "/" + std::string(spec.name)).c_str(), H5P_DEFAULT));
    EXPECT_TRUE(d.valid()) << group << "/" << spec.name;
    if (!d.valid()) return out;
    H5DataspaceId space(H5Dget_space(d.get()));
    std::vector<double> values(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())));
    if (!values.empty()) {
      EXPECT_GE(H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
                0);
    }
    out.push_back(std::move(values));
  }
  return out;
}

}  // namespace cranebench::test_support
