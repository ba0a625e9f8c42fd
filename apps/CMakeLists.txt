# The command line: every command in a static library (runAtshift, apps/cli.hpp) that the
# atshift executable and the CLI fuzz target (tests/fuzz) both link; main.cpp only calls it.
file(GLOB ATSHIFT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM ATSHIFT_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(atshift_cli_commands STATIC ${ATSHIFT_CLI_SOURCES})
target_compile_options(atshift_cli_commands PRIVATE -Wall -Wextra -Wpedantic)
target_include_directories(atshift_cli_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(atshift_cli_commands PUBLIC atshift atshift_reporting CLI11::CLI11 ${CMAKE_DL_LIBS})
if(ATSHIFT_MPI_LIBRARY)
  # The header for the types only; the library is loaded at run time (mpi_runtime.hpp).
  target_include_directories(atshift_cli_commands PRIVATE ${MPI_C_INCLUDE_DIRS})
  target_compile_definitions(atshift_cli_commands PRIVATE ATSHIFT_HAVE_MPI ATSHIFT_MPI_LIBRARY="${ATSHIFT_MPI_LIBRARY}")
endif()

add_executable(atshift_cli main.cpp)
set_target_properties(atshift_cli PROPERTIES OUTPUT_NAME atshift)
target_compile_options(atshift_cli PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(atshift_cli PRIVATE atshift_cli_commands)
install(TARGETS atshift_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
