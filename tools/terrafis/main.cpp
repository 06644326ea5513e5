// terrafis command-line entry point (subcommands are added by the CLI work).
#include <cstdio>

int main() {
  std::puts("terrafis " TERRAFIS_VERSION);
  return 0;
}
