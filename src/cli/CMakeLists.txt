add_executable(frlq main.cc model_command.cc evaluate_command.cc tune_command.cc
               identify_command.cc run_command.cc batch_command.cc init_command.cc
               excite_command.cc frf_command.cc
               example_configs.cc export_command.cc report_command.cc progress_line.cc)
if(TARGET MPI::MPI_CXX)
  # libmpi must precede Ipopt's sequential MUMPS on the link line: libmumps_common_seq exports a
  # stub MPI_Init that would otherwise interpose the real one (every rank would then believe it is
  # rank 0 of 1 and an `mpirun frlq batch` would hang).
  # CMake places a shared library after every static library that needs it, so the order of
  # target_link_libraries alone cannot move libmpi forward: name it among the link options,
  # which precede the objects, so that it is the first DT_NEEDED entry.
  target_link_libraries(frlq PRIVATE MPI::MPI_CXX)
  if(MPI_mpi_LIBRARY)
    target_link_options(frlq PRIVATE "LINKER:--no-as-needed" "${MPI_mpi_LIBRARY}")
  endif()
endif()
target_link_libraries(frlq PRIVATE frlq::core CLI11::CLI11)
foreach(area linear model control tune identify frf report pipeline export batch)
  if(TARGET frlq::${area})
    target_link_libraries(frlq PRIVATE frlq::${area})
  endif()
endforeach()
frlq_set_warnings(frlq)
install(TARGETS frlq RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
