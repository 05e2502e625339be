// Generated values of the build (see cmake/GenerateBuildInfo.cmake).
#pragma once
namespace frlq {
extern const char* const kBuildVersion;
extern const char* const kBuildGitCommit;
extern const char* const kBuildType;
}  // namespace frlq
