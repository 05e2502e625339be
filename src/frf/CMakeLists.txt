# frlq::frf: measured frequency responses from time logs (excitation design, Welch and periodic
# FRF estimation with coherence and confidence intervals, simulated experiments). FFTs come from
# FFTW3 (Debian libfftw3-dev, the field's standard), found through pkg-config. Sources are globbed
# like the other areas so that files can be added without editing this list. frlq::report draws
# the report.html of `frlq frf` (frf_report.h).
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET GLOBAL fftw3)
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
frlq_add_library(frf SOURCES ${sources} PUBLIC_LINKS frlq::model PRIVATE_LINKS PkgConfig::FFTW3 frlq::report
                 INTERNAL_HEADERS fft.h)
