// Consumer of the installed terrain component: prints where the shipped scenarios are found and
// whether a shipped scenario resolves and parses there (run from <prefix>/bin by the consumer test,
// so that the lookup beside the installed binary is what gets tested).
#include <iostream>
#include <string>

#include "terrafis/sim/scenario.h"

int main() {
  using namespace terrafis::terrain;
  std::cout << "scenario_dir=" << ShippedScenarioDir() << "\n";
  const std::string path = ResolveScenarioPath("mars_yard");
  std::cout << "mars_yard=" << path << "\n";
  Scenario s;
  std::string error;
  if (!LoadScenario(path, &s, &error)) {
    std::cout << "error=" << error << "\n";
    return 1;
  }
  std::cout << "name=" << s.name << "\n";
  return 0;
}
