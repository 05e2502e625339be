# frlq::batch. Sources are globbed so that several people can add files to the area at once;
# CONFIGURE_DEPENDS re-runs the glob on every build.
#
# The batch engine runs each job as a `frlq <kind> <config>` subprocess and does not use the
# tune/identify libraries, so it links only core (through report, for the HTML report). The frlq
# program links those areas itself.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(sources)
  frlq_add_library(batch SOURCES ${sources} PUBLIC_LINKS frlq::report frlq::core
                   PRIVATE_LINKS Threads::Threads)
  # Optional MPI (distributed batches). The top level asks FindMPI for the C component, which
  # needs the C language; the project enables only CXX, so fall back to the CXX component (it
  # provides the C API; the deprecated C++ bindings are skipped).
  set(frlq_batch_mpi_target "")
  if(FRLQ_WITH_MPI)
    if(MPI_C_FOUND)
      set(frlq_batch_mpi_target MPI::MPI_C)
    else()
      set(MPI_CXX_SKIP_MPICXX ON)
      find_package(MPI COMPONENTS CXX QUIET)
      if(MPI_CXX_FOUND)
        set(frlq_batch_mpi_target MPI::MPI_CXX)
      endif()
    endif()
  endif()
  if(frlq_batch_mpi_target)
    target_link_libraries(frlq_batch PRIVATE ${frlq_batch_mpi_target})
    target_compile_definitions(frlq_batch PRIVATE FRLQ_HAVE_MPI)
    message(STATUS "frlq::batch: MPI support on (${frlq_batch_mpi_target})")
  else()
    message(STATUS "frlq::batch: MPI support off (an mpirun launch of `frlq batch` fails)")
  endif()
endif()
