// SPDX-License-Identifier: BSD-3-Clause
// The single source of screwjet's version (read by CMake and by scikit-build-core).
#pragma once

#define SCREWJET_VERSION_MAJOR 0
#define SCREWJET_VERSION_MINOR 1
#define SCREWJET_VERSION_PATCH 0
#define SCREWJET_VERSION_STRING "0.1.0"
