// The precompiled header's own translation unit (CMakeLists.txt, omniguide_pch): CMake builds
// the header with this target's flags, which every target that reuses it shares.
