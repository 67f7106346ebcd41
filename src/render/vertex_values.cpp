#include "render/vertex_values.hpp"

#include <stdexcept>

namespace radfmm {

RgbField areaWeightedVertexValues(Index vertexCount,
                                  const Eigen::Matrix<int, Eigen::Dynamic, 3>& faces,
                                  const Eigen::VectorXd& faceArea, const RgbField& faceValue) {
  if (faceArea.size() != faces.rows() || faceValue.rows() != faces.rows()) {
    throw std::invalid_argument("areaWeightedVertexValues: one area and value per face");
  }
  RgbField sum = RgbField::Zero(vertexCount, 3);
  Eigen::VectorXd weight = Eigen::VectorXd::Zero(vertexCount);
  for (Index f = 0; f < faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const Index v = faces(f, k);
      sum.row(v) += faceArea(f) * faceValue.row(f);
      weight(v) += faceArea(f);
    }
  }
  for (Index v = 0; v < vertexCount; ++v) {
    if (weight(v) > 0.0) sum.row(v) /= weight(v);
  }
  return sum;
}

}  // namespace radfmm
