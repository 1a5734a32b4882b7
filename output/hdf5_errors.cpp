#include "output/hdf5_errors.hpp"

#include <hdf5.h>

#include <algorithm>
#include <mutex>
#include <string>
#include <vector>

#include "output/detail/hdf5_lock.hpp"

namespace cranebench {
namespace {

std::recursive_mutex& Hdf5Mutex() {
  static std::recursive_mutex mutex;
  return mutex;
}

struct ErrorEntry {
  std::string function;
  std::string description;
};

herr_t CollectErrorEntry(unsigned /*n*/, const H5E_error2_t* entry, void* client_data) {
  static_cast<std::vector<ErrorEntry>*>(client_data)
      ->push_back({entry->func_name != nullptr ? entry->func_name : "?",
                   entry->desc != nullptr ? entry->desc : ""});
  return 0;
}

std::string OneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

}  // namespace

Hdf5Lock::Hdf5Lock() : lock_(Hdf5Mutex()) {
  thread_local bool printing_off = false;
  if (!printing_off) {
    (void)H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    printing_off = true;
  }
}

void DisableHdf5ErrorPrinting() {
  const Hdf5Lock lock;
  (void)H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

std::string TakeHdf5ErrorStack() {
  const Hdf5Lock lock;
  // Taking a copy clears the default stack.
  const hid_t stack = H5Eget_current_stack();
  if (stack < 0) return "(HDF5 error stack unavailable)";
  std::vector<ErrorEntry> entries;
  (void)H5Ewalk2(stack, H5E_WALK_DOWNWARD, CollectErrorEntry, &entries);
  (void)H5Eclose_stack(stack);
  if (entries.empty()) return "";
  std::string out = OneLine(entries.front().description);
  if (entries.size() > 1) {
    out += ": " + entries.back().function + "(): " + OneLine(entries.back().description);
  }
  return out;
}

}  // namespace cranebench
