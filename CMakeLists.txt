# cel3d: builds the Rust crate through cargo, then the C and Fortran examples, and registers
# them with ctest (labels c, fortran). A missing Fortran compiler is reported as skipped.
cmake_minimum_required(VERSION 3.22)
project(cel3d VERSION 0.1.0 LANGUAGES C)

option(CEL3D_WITH_HDF5 "build with the cargo feature hdf5" ON)
option(CEL3D_WITH_MPI "build with the cargo feature mpi (needs an MPI: mpich + libmpich-dev, libclang-dev)" OFF)
set(CEL3D_CARGO_PROFILE release CACHE STRING "cargo profile for the library")
find_program(CARGO_EXECUTABLE cargo REQUIRED HINTS $ENV{HOME}/.cargo/bin)

include(CheckLanguage)
check_language(Fortran)
if(CMAKE_Fortran_COMPILER)
  enable_language(Fortran)
endif()

set(features "")
if(CEL3D_WITH_HDF5)
  list(APPEND features hdf5)
endif()
if(CEL3D_WITH_MPI)
  list(APPEND features mpi)
  if(CMAKE_Fortran_COMPILER)
    find_package(MPI REQUIRED COMPONENTS C Fortran)
  else()
    find_package(MPI REQUIRED COMPONENTS C)
  endif()
endif()
list(JOIN features "," features_csv)
set(cargo_features_arg --no-default-features)
if(features_csv)
  list(APPEND cargo_features_arg --features=${features_csv})
endif()

set(CARGO_TARGET_DIR ${CMAKE_SOURCE_DIR}/target CACHE PATH "cargo target directory (shared with cargo test)")
set(CEL3D_LIBDIR ${CARGO_TARGET_DIR}/${CEL3D_CARGO_PROFILE})
set(CEL3D_INCDIR ${CMAKE_SOURCE_DIR}/include)

set(cargo_env CARGO_TARGET_DIR=${CARGO_TARGET_DIR})
if(CEL3D_WITH_MPI)
  list(APPEND cargo_env MPICC=${MPI_C_COMPILER}) # rsmpi builds against the MPI CMake found
endif()
add_custom_target(cel3d_cargo ALL
  COMMAND ${CMAKE_COMMAND} -E env ${cargo_env}
          ${CARGO_EXECUTABLE} build --profile ${CEL3D_CARGO_PROFILE} --lib --bin cel3d
          --manifest-path ${CMAKE_SOURCE_DIR}/Cargo.toml ${cargo_features_arg}
  BYPRODUCTS ${CEL3D_LIBDIR}/libcel3d.so ${CEL3D_LIBDIR}/libcel3d.a
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} USES_TERMINAL)

add_library(cel3d_shared SHARED IMPORTED GLOBAL)
set_target_properties(cel3d_shared PROPERTIES IMPORTED_LOCATION ${CEL3D_LIBDIR}/libcel3d.so
  IMPORTED_SONAME libcel3d.so INTERFACE_INCLUDE_DIRECTORIES ${CEL3D_INCDIR})
add_dependencies(cel3d_shared cel3d_cargo)

include(GNUInstallDirs)
# Native libraries a static link of libcel3d.a needs (rustc --print native-static-libs on
# Linux/glibc: the Rust standard library's, plus HDF5 when built with it).
set(CEL3D_NATIVE_LIBS "-lgcc_s -lutil -lrt -lpthread -lm -ldl -lc")
if(CEL3D_WITH_HDF5)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(CEL3D_HDF5 QUIET hdf5)
  endif()
  if(CEL3D_HDF5_FOUND)
    list(JOIN CEL3D_HDF5_LDFLAGS " " hdf5_flags)
    set(CEL3D_NATIVE_LIBS "${hdf5_flags} ${CEL3D_NATIVE_LIBS}")
  else()
    set(CEL3D_NATIVE_LIBS "-lhdf5 ${CEL3D_NATIVE_LIBS}")
  endif()
endif()
if(CEL3D_WITH_MPI)
  list(JOIN MPI_C_LIBRARIES " " mpi_libs)
  set(CEL3D_NATIVE_LIBS "${mpi_libs} ${CEL3D_NATIVE_LIBS}")
endif()
string(REPLACE " " ";" CEL3D_NATIVE_LIBS_CMAKE "${CEL3D_NATIVE_LIBS}")
configure_file(cmake/cel3dConfig.cmake.in ${CMAKE_BINARY_DIR}/cel3dConfig.cmake @ONLY)
configure_file(cmake/cel3d.pc.in ${CMAKE_BINARY_DIR}/cel3d.pc @ONLY)
configure_file(cmake/cel3d-fortran.pc.in ${CMAKE_BINARY_DIR}/cel3d-fortran.pc @ONLY)
include(CMakePackageConfigHelpers)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cel3dConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES include/cel3d.h include/cel3d.f90 DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CEL3D_LIBDIR}/libcel3d.so ${CEL3D_LIBDIR}/libcel3d.a DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(PROGRAMS ${CEL3D_LIBDIR}/cel3d DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${CMAKE_BINARY_DIR}/cel3dConfig.cmake ${CMAKE_BINARY_DIR}/cel3dConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cel3d)
install(FILES ${CMAKE_BINARY_DIR}/cel3d.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

enable_testing()
set(warn -Wall -Wextra -Werror)

add_executable(c_sod c-examples/sod.c)
target_compile_options(c_sod PRIVATE ${warn})
target_link_libraries(c_sod PRIVATE cel3d_shared m)
add_executable(c_host_loop c-examples/host_loop.c)
target_compile_options(c_host_loop PRIVATE ${warn})
target_link_libraries(c_host_loop PRIVATE cel3d_shared m)
add_executable(c_rebar_bar c-examples/rebar_bar.c)
target_compile_options(c_rebar_bar PRIVATE ${warn})
target_link_libraries(c_rebar_bar PRIVATE cel3d_shared m)
add_executable(c_bad_input c-examples/bad_input.c)
target_compile_options(c_bad_input PRIVATE ${warn})
target_link_libraries(c_bad_input PRIVATE cel3d_shared m)

foreach(axis x y z)
  add_test(NAME c_sod_${axis}_100 COMMAND c_sod ${axis} 100)
  set_tests_properties(c_sod_${axis}_100 PROPERTIES LABELS c)
endforeach()
add_test(NAME c_sod_x_200 COMMAND c_sod x 200)
add_test(NAME c_bad_input COMMAND c_bad_input)
add_test(NAME c_rebar_bar COMMAND c_rebar_bar)
set_tests_properties(c_rebar_bar PROPERTIES LABELS c PASS_REGULAR_EXPRESSION "PASS")
# a host owning the time loop (capped steps, zero-copy views) against the runner on one scene
add_test(NAME runner_sod COMMAND ${CEL3D_LIBDIR}/cel3d run ${CMAKE_SOURCE_DIR}/scenes/verification/sod.toml
  --quiet --threads 1 --out ${CMAKE_BINARY_DIR}/runner_sod)
set_tests_properties(runner_sod PROPERTIES FIXTURES_SETUP runner_sod LABELS c)
add_test(NAME c_host_loop COMMAND c_host_loop ${CMAKE_BINARY_DIR}/runner_sod/history.csv)
set_tests_properties(c_host_loop PROPERTIES FIXTURES_REQUIRED runner_sod LABELS c)
# SIGKILL at 20 random moments: only complete files, and --restart finishes bit-identical
add_test(NAME kill_test COMMAND ${CMAKE_SOURCE_DIR}/tools/kill_test.sh 20 ${CEL3D_LIBDIR}/cel3d)
set_tests_properties(kill_test PROPERTIES LABELS "kill" TIMEOUT 900)
set_tests_properties(c_sod_x_200 PROPERTIES LABELS c)
set_tests_properties(c_bad_input PROPERTIES LABELS "c;misuse")

# The misuse program again under AddressSanitizer (the C side instrumented; ASan's allocator
# also checks every malloc/free of the Rust library, and LeakSanitizer reports leaks at exit).
include(CheckCSourceCompiles)
set(CMAKE_REQUIRED_FLAGS -fsanitize=address)
set(CMAKE_REQUIRED_LINK_OPTIONS -fsanitize=address)
check_c_source_compiles("int main(void) { return 0; }" CEL3D_HAVE_ASAN)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LINK_OPTIONS)
if(CEL3D_HAVE_ASAN)
  add_executable(c_bad_input_asan c-examples/bad_input.c)
  target_compile_options(c_bad_input_asan PRIVATE ${warn} -fsanitize=address -fno-omit-frame-pointer -g)
  target_link_options(c_bad_input_asan PRIVATE -fsanitize=address)
  target_link_libraries(c_bad_input_asan PRIVATE cel3d_shared m)
  add_test(NAME c_bad_input_asan COMMAND c_bad_input_asan)
  set_tests_properties(c_bad_input_asan PROPERTIES LABELS "c;misuse;asan"
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:exitcode=9;CEL_NUM_THREADS=1")
endif()

find_program(VALGRIND valgrind)
if(VALGRIND)
  add_test(NAME c_bad_input_valgrind
    COMMAND ${VALGRIND} --error-exitcode=9 --leak-check=full --errors-for-leak-kinds=definite $<TARGET_FILE:c_bad_input>)
  set_tests_properties(c_bad_input_valgrind PROPERTIES LABELS "c;misuse;valgrind" ENVIRONMENT "CEL_NUM_THREADS=1")
else()
  add_test(NAME c_bad_input_valgrind COMMAND ${CMAKE_COMMAND} -E echo "valgrind not installed")
  set_tests_properties(c_bad_input_valgrind PROPERTIES LABELS "c;valgrind" SKIP_REGULAR_EXPRESSION "not installed")
endif()

if(CMAKE_Fortran_COMPILER)
  add_library(cel3d_fortran STATIC include/cel3d.f90)
  set_target_properties(cel3d_fortran PROPERTIES Fortran_MODULE_DIRECTORY ${CMAKE_BINARY_DIR}/mod)
  target_include_directories(cel3d_fortran PUBLIC ${CMAKE_BINARY_DIR}/mod)
  install(TARGETS cel3d_fortran ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES ${CMAKE_BINARY_DIR}/mod/cel3d.mod DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(FILES ${CMAKE_BINARY_DIR}/cel3d-fortran.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
  add_executable(f_sedov fortran-examples/sedov.f90)
  target_link_libraries(f_sedov PRIVATE cel3d_fortran cel3d_shared)
  add_test(NAME f_sedov_32 COMMAND f_sedov 32)
  set_tests_properties(f_sedov_32 PROPERTIES LABELS fortran)
else()
  add_test(NAME f_sedov_32 COMMAND ${CMAKE_COMMAND} -E echo "Fortran compiler not found: skipped")
  set_tests_properties(f_sedov_32 PROPERTIES LABELS fortran SKIP_REGULAR_EXPRESSION "skipped")
endif()

# MPI hosts (label mpi): two groups of 2 ranks, one decomposed simulation per group, each
# checked bit for bit against the same scene run alone; MPI used again after cel_sim_destroy.
if(CEL3D_WITH_MPI)
  set(mpi_env "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
  add_executable(c_mpi_host c-examples/mpi_host.c)
  target_compile_options(c_mpi_host PRIVATE ${warn})
  target_link_libraries(c_mpi_host PRIVATE cel3d_shared MPI::MPI_C)
  set(mpi_hosts c_mpi_host)
  if(CMAKE_Fortran_COMPILER)
    add_executable(f_mpi_host fortran-examples/mpi_host.f90)
    target_link_libraries(f_mpi_host PRIVATE cel3d_fortran cel3d_shared MPI::MPI_Fortran)
    list(APPEND mpi_hosts f_mpi_host)
  endif()
  foreach(t ${mpi_hosts})
    add_test(NAME ${t}_np4 COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 4 ${MPIEXEC_PREFLAGS}
             $<TARGET_FILE:${t}> ${MPIEXEC_POSTFLAGS})
    # every rank must report: a run that fell back to one rank per process would not print 3/4
    set_tests_properties(${t}_np4 PROPERTIES ENVIRONMENT "${mpi_env}" TIMEOUT 300 LABELS mpi
                         PASS_REGULAR_EXPRESSION "rank 3/4 ok")
  endforeach()
endif()

# Install into a temporary prefix and build the C and Fortran examples out of tree against it,
# with find_package(cel3d) and with plain cc/gfortran + pkg-config (tests/install/run.sh).
add_test(NAME install_and_build COMMAND ${CMAKE_SOURCE_DIR}/tests/install/run.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(install_and_build PROPERTIES LABELS "install" TIMEOUT 600)

# The XDMF time series and HDF5 fields read back with h5py and an XML parser (tests/readback)
add_test(NAME xdmf_readback COMMAND ${CMAKE_SOURCE_DIR}/tests/readback/run.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR} ${CEL3D_LIBDIR}/cel3d)
set_tests_properties(xdmf_readback PROPERTIES LABELS "output" TIMEOUT 600)
