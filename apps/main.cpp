// atshift: the command-line program (apps/cli.hpp). See README.md for a tour.
#include "atshift/core/allocator_policy.hpp"
#include "cli.hpp"

int main(int argc, char** argv) {
  atshift::keepFreedMemoryInProcess();  // MUMPS's workspace is not page-faulted in per factorisation
  return atshift::cli::runAtshift(argc, argv);
}
