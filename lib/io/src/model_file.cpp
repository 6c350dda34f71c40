// ModelReader and ModelWriter in libhierface: argument checks that need no
// file, then the HDF5 back-end module (model_backend.hpp says why it is a
// module).
#include "hierface/io/model_file.hpp"

#include "hierface/core/error.hpp"
#include "model_backend.hpp"

namespace hf::io {

ModelWriter::ModelWriter(std::unique_ptr<detail::WriterBackend> impl) : impl_(std::move(impl)) {}
ModelWriter::ModelWriter(ModelWriter&&) noexcept = default;
ModelWriter& ModelWriter::operator=(ModelWriter&&) noexcept = default;
ModelWriter::~ModelWriter() = default;

ModelWriter ModelWriter::create(const std::string& path, const std::string& modelId)
{
    return ModelWriter(detail::backend().createWriter(path, modelId));
}

ModelWriter ModelWriter::update(const std::string& path)
{
    return ModelWriter(detail::backend().updateWriter(path));
}

void ModelWriter::resetGroup(const std::string& group)
{
    if (group.empty() || group[0] != '/' || group == "/")
        throw InvalidArgument("model group paths are absolute and not the root: '" + group + "'");
    impl_->resetGroup(group);
}

void ModelWriter::writeInt8Matrix(const std::string& path, const Int8Rows& m)
{
    impl_->writeInt8Matrix(path, m);
}

void ModelWriter::writeMatrix(const std::string& path, const Eigen::MatrixXd& m, bool asFloat32)
{
    impl_->writeMatrix(path, m, asFloat32);
}

void ModelWriter::writeVector(const std::string& path, const Eigen::VectorXd& v, bool asFloat32)
{
    impl_->writeVector(path, v, asFloat32);
}

void ModelWriter::writeIntVector(const std::string& path, const std::vector<int>& v)
{
    impl_->writeIntVector(path, v);
}

void ModelWriter::setAttribute(const std::string& object, const std::string& name, const std::string& value)
{
    impl_->setAttribute(object, name, value);
}

void ModelWriter::setAttribute(const std::string& object, const std::string& name, double value)
{
    impl_->setAttribute(object, name, value);
}

void ModelWriter::setAttribute(const std::string& object, const std::string& name, std::int64_t value)
{
    impl_->setAttribute(object, name, value);
}

const std::string& ModelWriter::modelId() const { return impl_->modelId(); }
void ModelWriter::commit() { impl_->commit(); }

ModelReader::ModelReader(const std::string& path) : impl_(detail::backend().openReader(path)) {}
ModelReader::ModelReader(ModelReader&&) noexcept = default;
ModelReader::~ModelReader() = default;

const std::string& ModelReader::path() const { return impl_->path(); }
const std::string& ModelReader::modelId() const { return impl_->modelId(); }
int ModelReader::formatVersion() const { return impl_->formatVersion(); }
bool ModelReader::has(const std::string& path) const { return impl_->has(path); }

void ModelReader::require(const std::string& group) const
{
    if (!has(group))
        throw FormatError(withPath(path(), "the model has no " + group + " group (was this stage built into it?)"));
}

std::vector<std::string> ModelReader::children(const std::string& group) const
{
    require(group);
    return impl_->children(group);
}

Eigen::MatrixXd ModelReader::readMatrix(const std::string& path, int rows, int cols) const
{
    return impl_->readMatrix(path, rows, cols);
}

Int8Rows ModelReader::readInt8Matrix(const std::string& path, int rows, int cols) const
{
    return impl_->readInt8Matrix(path, rows, cols);
}

Eigen::MatrixXf ModelReader::readMatrixFloat(const std::string& path, int rows, int cols) const
{
    return impl_->readMatrixFloat(path, rows, cols);
}

Eigen::VectorXd ModelReader::readVector(const std::string& path, int size) const
{
    return impl_->readVector(path, size);
}

std::vector<int> ModelReader::readIntVector(const std::string& path) const { return impl_->readIntVector(path); }

std::string ModelReader::stringAttribute(const std::string& object, const std::string& name) const
{
    return impl_->stringAttribute(object, name);
}

double ModelReader::doubleAttribute(const std::string& object, const std::string& name) const
{
    return impl_->doubleAttribute(object, name);
}

std::int64_t ModelReader::intAttribute(const std::string& object, const std::string& name) const
{
    return impl_->intAttribute(object, name);
}

bool ModelReader::hasAttribute(const std::string& object, const std::string& name) const
{
    return impl_->hasAttribute(object, name);
}

}  // namespace hf::io
