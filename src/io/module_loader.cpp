// Opening the optional modules with dlopen (module_loader.hpp).
#include "io/module_loader.hpp"

#include <kcgmm/core/error.hpp>

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <system_error>

#ifndef KCGMM_INSTALL_MODULE_DIR
#error "KCGMM_INSTALL_MODULE_DIR (the install's module folder) is set by src/io/CMakeLists.txt"
#endif
#ifndef KCGMM_MODULE_DIR_FROM_BIN
#error "KCGMM_MODULE_DIR_FROM_BIN (the module folder relative to the install's bin/) is set by src/io/CMakeLists.txt"
#endif

namespace kcgmm::io {
namespace {

namespace fs = std::filesystem;

struct Loaded {
  std::mutex mutex;
  std::map<std::string, void*> handles;  // module name → dlopen handle
};

Loaded& loaded() {
  static Loaded l;
  return l;
}

// The folder of the shared object (or program) that holds this function.
fs::path folder_of_this_code() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&folder_of_this_code), &info) == 0 || !info.dli_fname || !*info.dli_fname)
    return {};
  std::error_code error;
  const fs::path file = fs::canonical(info.dli_fname, error);
  return error ? fs::path() : file.parent_path();
}

fs::path folder_of_program() {
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  return error ? fs::path() : exe.parent_path();
}

std::string file_name(const std::string& module) { return "lib" + module + ".so"; }

}  // namespace

std::vector<std::string> module_search_dirs() {
  std::vector<std::string> dirs;
  auto add = [&](const fs::path& dir) {
    if (dir.empty()) return;
    const std::string d = dir.lexically_normal().string();
    if (std::find(dirs.begin(), dirs.end(), d) == dirs.end()) dirs.push_back(d);
  };
  if (const char* env = std::getenv("KCGMM_MODULE_DIR"); env && *env) add(env);
  const fs::path program = folder_of_program(), code = folder_of_this_code();
  for (const fs::path& base : {program, code}) {
    if (base.empty()) continue;
    add(base / KCGMM_MODULE_DIR_FROM_BIN);
#ifdef KCGMM_MODULE_DIR_FROM_PYTHON  // the Python module's install folder → the modules (python/CMakeLists.txt)
    add(base / KCGMM_MODULE_DIR_FROM_PYTHON);
#endif
    add(base / ".." / "lib" / "kcgmm");
  }
  add(KCGMM_INSTALL_MODULE_DIR);
  return dirs;
}

void* module_symbol(const std::string& module, const std::string& symbol, const std::string& file,
                    const std::string& needed_for) {
  Loaded& l = loaded();
  const std::lock_guard<std::mutex> lock(l.mutex);
  void*& handle = l.handles[module];
  if (!handle) {
    const std::string name = file_name(module);
    std::string searched, reason;
    for (const std::string& dir : module_search_dirs()) {
      searched += (searched.empty() ? "" : ", ") + dir;
      const fs::path path = fs::path(dir) / name;
      std::error_code error;
      if (!fs::exists(path, error)) continue;
      handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (handle) break;
      const char* why = dlerror();
      reason = path.string() + " does not load: " + (why ? why : "unknown reason");
      break;  // a broken module is reported, not skipped for an older one further down
    }
    if (!handle) {
      l.handles.erase(module);
      throw InputError(
          file, needed_for + " needs the module " + name + ": " +
                    (reason.empty() ? "not found in " + searched + " (set KCGMM_MODULE_DIR to its folder)" : reason));
    }
  }
  dlerror();
  void* address = dlsym(handle, symbol.c_str());
  if (!address) {
    const char* why = dlerror();
    throw InputError(file, needed_for + ": the module " + file_name(module) + " has no " + symbol + " (" +
                               (why ? why : "not found") + "); it does not belong to this kcgmm build");
  }
  return address;
}

bool module_loaded(const std::string& module) {
  Loaded& l = loaded();
  const std::lock_guard<std::mutex> lock(l.mutex);
  return l.handles.count(module) > 0;
}

}  // namespace kcgmm::io
