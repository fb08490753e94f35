#pragma once
/// @file texturepreview.h
/// @brief A texture image for the GUI, loaded through the mapping library's texture
/// loader (levelset::texturemap::TextureSet, OpenImageIO: any format the CLI maps) and drawn
/// with its lookups, so the picture shows what the mapping will sample (sRGB, linear
/// float images converted) and a file the mapping would refuse is refused here too.

#include <QImage>
#include <QString>

namespace surfeltex::texturemap {

/// The image at `path`, at most `maxSide` pixels on its longer side (MIP-filtered lookups
/// at the pixel centres). Null and `error` (naming the file) if it cannot be used.
QImage loadTexturePreview(const QString& path, int maxSide, QString* error);

} // namespace surfeltex::texturemap
