#pragma once
/// @file surfelio.h
/// @brief Reading and writing surfel files for the viewer: SFL (through libsfl) and the
/// text format xyzn (`x y z nx ny nz radius [r g b]`, one surfel a line).
/// Errors throw std::runtime_error with "FILE: WHAT".

#include "surfelscene.h"

#include <QString>

namespace surfeltex {

/// True if the suffix says xyzn (.xyzn, .txt); everything else is read as SFL.
bool isXyznFile(const QString& path);

SurfelData readXyzn(const QString& path);
void writeXyzn(const QString& path, const SurfelData& data);

/// Reads an SFL or xyzn file (chosen by suffix).
SurfelData readSurfelFile(const QString& path);
/// Writes an SFL or xyzn file (chosen by suffix), through a temporary file and a rename.
void writeSurfelFile(const QString& path, const SurfelData& data);

/// A unit sphere of `count` surfels on a Fibonacci spiral (evenly spread, in order of
/// height, so the order is spatially clustered), radii so neighbouring discs overlap:
/// a model of any size for benchmarks and tests. `count` >= 1.
SurfelData makeSphere(int count);

/// Whether this build can read and write SFL (libsfl is linked).
bool sflSupported();

} // namespace surfeltex
