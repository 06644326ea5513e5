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
#include <system_error>
#include <vector>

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

// Generated evaluators compiled together into one shared object and loaded: each entry's
// driver_<prefix>(in, out, rows) evaluates rows of double inputs into double outputs, with one
// state carried across the rows when the header has one. Tests so evaluate the generated code
// itself (not a re-implementation of it), with one compiler run per variant.
class CompiledEvaluators {
 public:
  using Fn = void (*)(const double* in, double* out, int rows);
  struct Entry {
    std::string prefix;  // a C identifier, unique among the entries
    std::string header;
    bool has_state = false;
  };
  CompiledEvaluators() = default;
  CompiledEvaluators(const CompiledEvaluators&) = delete;
  CompiledEvaluators& operator=(const CompiledEvaluators&) = delete;
  ~CompiledEvaluators() {
    if (handle_) ::dlclose(handle_);
    std::error_code ignored;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ignored);
  }

  // Writes the headers and a driver, compiles with `compiler` and the strict flags, loads.
  bool Build(const std::string& compiler, bool cpp, bool single, const std::vector<Entry>& entries,
             const std::string& dir_name, std::string* error) {
    dir_ = ScratchDir(dir_name);
    const std::string real = single ? "float" : "double";
    std::ostringstream d;
    for (const Entry& e : entries) {
      const std::string file = "gen_" + e.prefix + (cpp ? ".hpp" : ".h");
      WriteText(dir_ / file, e.header);
      d << "#include \"" << file << "\"\n";
    }
    for (const Entry& e : entries) {
      std::string P = e.prefix;
      for (char& c : P) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      const std::string n_in = cpp ? e.prefix + "::N_IN" : P + "_N_IN";
      const std::string n_out = cpp ? e.prefix + "::N_OUT" : P + "_N_OUT";
      const std::string fn = "driver_" + e.prefix;
      const std::string linkage = cpp ? "extern \"C\" " : "";
      d << linkage << "void " << fn << "(const double* in, double* out, int rows);\n"
        << linkage << "void " << fn << "(const double* in, double* out, int rows) {\n  int r, k;\n";
      if (e.has_state) {
        d << (cpp ? "  " + e.prefix + "::State state;\n"
                  : "  " + e.prefix + "_state state;\n  " + e.prefix + "_state_init(&state);\n");
      }
      d << "  for (r = 0; r < rows; ++r) {\n"
        << "    " << real << " i[" << n_in << " + 1], o[" << n_out << " + 1];\n"
        << "    for (k = 0; k < " << n_in << "; ++k) i[k] = (" << real << ")in[r * " << n_in
        << " + k];\n"
        << "    " << (cpp ? e.prefix + "::eval" : e.prefix + "_eval") << "(i, o"
        << (e.has_state ? ", &state" : "") << ");\n"
        << "    for (k = 0; k < " << n_out << "; ++k) out[r * " << n_out << " + k] = o[k];\n"
        << "  }\n}\n";
    }
    const std::string src = cpp ? "driver.cpp" : "driver.c";
    WriteText(dir_ / src, d.str());
    const std::string so = (dir_ / "driver.so").string();
    const std::string cmd = compiler + " " + StrictFlags(cpp) + " -O2 -fPIC -shared -o " + so +
                            " " + (dir_ / src).string() + " -lm";
    std::string output;
    if (Run(cmd, &output) != 0) {
      *error = cmd + "\n" + output.substr(0, 20000);
      return false;
    }
    handle_ = ::dlopen(so.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle_) {
      *error = ::dlerror();
      return false;
    }
    return true;
  }

  Fn Find(const std::string& prefix) const {
    return handle_ ? reinterpret_cast<Fn>(::dlsym(handle_, ("driver_" + prefix).c_str())) : nullptr;
  }

 private:
  void* handle_ = nullptr;
  std::filesystem::path dir_;
};

// One generated evaluator on its own.
class CompiledEvaluator {
 public:
  bool Build(const std::string& compiler, bool cpp, bool single, bool has_state,
             const std::string& prefix, const std::string& header, const std::string& dir_name,
             std::string* error) {
    if (!all_.Build(compiler, cpp, single, {{prefix, header, has_state}}, dir_name, error))
      return false;
    fn_ = all_.Find(prefix);
    if (!fn_) *error = "driver_" + prefix + " not found";
    return fn_ != nullptr;
  }
  void Eval(const double* in, double* out, int rows) const { fn_(in, out, rows); }

 private:
  CompiledEvaluators all_;
  CompiledEvaluators::Fn fn_ = nullptr;
};

}  // namespace terrafis::fis::testing
