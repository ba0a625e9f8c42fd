# libFuzzer targets (option ATSHIFT_FUZZ, clang only; the top-level CMakeLists.txt compiles
# everything with -fsanitize=fuzzer-no-link,address,undefined). Run them with scripts/fuzz.sh.
#   fuzz_gearbox_loader     parseGearbox on arbitrary text, then the gear table, reduced gearboxes, writer
#   fuzz_powertrain_loader  parsePowertrain on arbitrary text, then the scenarios' operating points
#   fuzz_cli                runAtshift on arbitrary argument lists (no simulate, no --out)
foreach(target fuzz_gearbox_loader fuzz_powertrain_loader fuzz_cli)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${target} PRIVATE
    ATSHIFT_GEARBOX_DIR="${PROJECT_SOURCE_DIR}/gearboxes"
    ATSHIFT_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  target_link_libraries(${target} PRIVATE atshift yaml-cpp)
endforeach()
target_link_libraries(fuzz_cli PRIVATE atshift_cli_commands)
