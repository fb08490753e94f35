#pragma once
/// @file surfelio.h
/// @brief Reading and writing surfel files for the viewer, through the library's one SFL
/// bridge and one xyzn reader and writer (levelset/surfels): SFL, and the text format xyzn
/// (`x y z nx ny nz [radius [r g b]]`, one surfel a line). Errors are the readers' own
/// (sfl::Error with the byte offset, levelset::Error with the line), never rewrapped.

#include "surfelscene.h"

#include <QString>

namespace surfeltex {

/// True if the suffix says xyzn (.xyzn, .txt); everything else is read as SFL.
bool isXyznFile(const QString& path);

/// Reads an SFL or xyzn file (chosen by suffix).
SurfelData readSurfelFile(const QString& path);
/// Writes an SFL or xyzn file (chosen by suffix), through a temporary file and a rename. SFL
/// keeps every other field of the scene the surfels came from.
void writeSurfelFile(const QString& path, const SurfelData& data);

/// The viewer's data of a cloud: its colours shown where it has them, else light grey.
SurfelData surfelDataFromCloud(levelset::surfels::SurfelCloud cloud, const QString& title);

/// A unit sphere of `count` surfels on a Fibonacci spiral (evenly spread, in order of
/// height, so the order is spatially clustered), radii so neighbouring discs overlap:
/// a model of any size for benchmarks and tests. `count` >= 1.
SurfelData makeSphere(int count);

} // namespace surfeltex
