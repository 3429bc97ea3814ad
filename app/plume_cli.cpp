// plume-cli: the headless front end. Parses options, calls core, maps errors to exit codes
// (0 ok, 2 usage, 3 bad input, 4 internal). All work lives in core/.
#include <cstdio>

#include "util/error.h"

int main(int argc, char** argv) {
  (void)argc;
  (void)argv;
  std::fprintf(stderr, "plume-cli: no commands yet\n");
  return 2;
}
