#pragma once
/// @file sflbridge.h
/// @brief The one place where the viewer talks to libsfl (SFL <-> SurfelData).

#include "surfelscene.h"

namespace surfeltex {

bool sflBridgeAvailable();
SurfelData readSfl(const QString& path);
void writeSfl(const QString& path, const SurfelData& data);

} // namespace surfeltex
