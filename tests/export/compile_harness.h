// Test-only: compiles a generated header with a real C/C++ compiler into a shared object and loads
// it, so that tests evaluate the generated code itself (not a re-implementation of it).
#pragma once

#include <dlfcn.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace terrafis::fis::testing {

// The flags every generated header must pass.
inline std::string StrictFlags(bool cpp) {
  return cpp ? "-std=c++17 -Wall -Wextra -Werror -pedantic"
             : "-std=c99 -Wall -Wextra -Werror -pedantic";
}

inline std::filesystem::path ScratchDir(const std::string& name) {
  std::filesystem::path dir = std::filesystem::temp_directory_path() /
                              ("terrafis_export_" + std::to_string(::getpid())) / name;
  std::filesystem::create_directories(dir);
  return dir;
}

inline void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs a shell command; returns its exit status and (in *output) what it printed.
inline int Run(const std::string& command, std::string* output) {
  std::string full = command + " 2>&1";
  FILE* pipe = ::popen(full.c_str(), "r");
  if (!pipe) return -1;
  char buf[4096];
  std::size_t n;
  output->clear();
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) output->append(buf, n);
  return ::pclose(pipe);
}

// A generated evaluator loaded from a shared object: rows of double inputs → double outputs,
// with one state carried across the rows when the header has one.
class CompiledEvaluator {
 public:
  using Fn = void (*)(const double* in, double* out, int rows);
  CompiledEvaluator() = default;
  CompiledEvaluator(const CompiledEvaluator&) = delete;
  CompiledEvaluator& operator=(const CompiledEvaluator&) = delete;
  ~CompiledEvaluator() {
    if (handle_) ::dlclose(handle_);
  }

  // Writes `header` and a driver, compiles with `compiler` and the strict flags, loads the result.
  bool Build(const std::string& compiler, bool cpp, bool single, bool has_state,
             const std::string& prefix, const std::string& header, const std::string& dir_name,
             std::string* error) {
    auto dir = ScratchDir(dir_name);
    std::string ext = cpp ? "hpp" : "h";
    WriteText(dir / ("generated." + ext), header);
    std::string real = single ? "float" : "double";
    std::ostringstream d;
    if (cpp) {
      d << "#include \"generated.hpp\"\n"
        << "extern \"C\" void driver_eval(const double* in, double* out, int rows);\n"
        << "extern \"C\" void driver_eval(const double* in, double* out, int rows) {\n"
        << (has_state ? "  " + prefix + "::State state;\n" : "")
        << "  for (int r = 0; r < rows; ++r) {\n"
        << "    " << real << " i[" << prefix << "::N_IN + 1], o[" << prefix << "::N_OUT + 1];\n"
        << "    for (int k = 0; k < " << prefix << "::N_IN; ++k) i[k] = (" << real << ")in[r * "
        << prefix << "::N_IN + k];\n"
        << "    " << prefix << "::eval(i, o" << (has_state ? ", &state" : "") << ");\n"
        << "    for (int k = 0; k < " << prefix << "::N_OUT; ++k) out[r * " << prefix
        << "::N_OUT + k] = o[k];\n  }\n}\n";
    } else {
      std::string P = prefix;
      for (char& c : P) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      d << "#include \"generated.h\"\n"
        << "void driver_eval(const double* in, double* out, int rows);\n"
        << "void driver_eval(const double* in, double* out, int rows) {\n  int r, k;\n"
        << (has_state ? "  " + prefix + "_state state;\n  " + prefix + "_state_init(&state);\n"
                      : "")
        << "  for (r = 0; r < rows; ++r) {\n"
        << "    " << real << " i[" << P << "_N_IN + 1], o[" << P << "_N_OUT + 1];\n"
        << "    for (k = 0; k < " << P << "_N_IN; ++k) i[k] = (" << real << ")in[r * " << P
        << "_N_IN + k];\n"
        << "    " << prefix << "_eval(i, o" << (has_state ? ", &state" : "") << ");\n"
        << "    for (k = 0; k < " << P << "_N_OUT; ++k) out[r * " << P << "_N_OUT + k] = o[k];\n"
        << "  }\n}\n";
    }
    std::string src = cpp ? "driver.cpp" : "driver.c";
    WriteText(dir / src, d.str());
    std::string so = (dir / "driver.so").string();
    std::string cmd = compiler + " " + StrictFlags(cpp) + " -O2 -fPIC -shared -o " + so + " " +
                      (dir / src).string() + " -lm";
    std::string output;
    if (Run(cmd, &output) != 0) {
      *error = cmd + "\n" + output;
      return false;
    }
    handle_ = ::dlopen(so.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle_) {
      *error = ::dlerror();
      return false;
    }
    fn_ = reinterpret_cast<Fn>(::dlsym(handle_, "driver_eval"));
    if (!fn_) {
      *error = "driver_eval not found";
      return false;
    }
    return true;
  }

  void Eval(const double* in, double* out, int rows) const { fn_(in, out, rows); }

 private:
  void* handle_ = nullptr;
  Fn fn_ = nullptr;
};

}  // namespace terrafis::fis::testing
