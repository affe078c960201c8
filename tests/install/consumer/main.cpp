// Prints A(3,1) of the thesis linearisation; the test expects 16.9502.
#include <cstdio>

#include "armctl/linear/linearization.hpp"

int main() {
  const auto lin = armctl::linear::LinearizeAtConfiguration({}, {0.0, 0.0});
  std::printf("%.4f\n", lin.sys.A(2, 0));
  return 0;
}
