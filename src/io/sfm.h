// The Surrey Face Model's binary files as eos writes them (cereal binary archive, version 1):
// a PCA shape model and expression blendshapes. Layout: ../shared/data/sfm/README.md.
#pragma once
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace facerig::io {

struct SfmShapeModel {
  Eigen::MatrixXd mean;         // #V by 3, mm
  Eigen::MatrixXd basis;        // 3#V by K orthonormal columns, rows x0 y0 z0 x1 ...
  Eigen::VectorXd eigenvalues;  // K variances, mm^2, descending
  Eigen::MatrixXi F;            // #F by 3
  Eigen::MatrixXd uv;           // #V by 2 (u right, v down, as stored)
};

struct SfmBlendshape {
  std::string name;   // "anger", "disgust", "fear", "happiness", "sadness", "surprise"
  Eigen::MatrixXd D;  // #V by 3 displacement at weight 1, mm
};

/// Reads sfm_shape_3448.bin. Throws naming the file for another version, a truncated or
/// overlong file, or sizes that disagree.
SfmShapeModel read_sfm_shape(const std::filesystem::path& path);

/// Reads expression_blendshapes_3448.bin; each must have `vertices` vertices (when > 0).
std::vector<SfmBlendshape> read_sfm_blendshapes(const std::filesystem::path& path, Eigen::Index vertices = 0);

}  // namespace facerig::io
