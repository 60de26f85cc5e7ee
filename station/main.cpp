// The `station` program.
#include <iostream>

#include "station/app.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv, argv + argc);
  return station::runStation(args, std::cout, std::cerr);
}
