// ModelReader and ModelWriter in libhierface: argument checks that need no
// file, then the HDF5 back-end module (model_backend.hpp says why it is a
// module).
#include "hierface/io/model_file.hpp"

#include "hierface/core/error.hpp"
#include "model_backend.hpp"

#include <mutex>

namespace hf::io {

namespace {

// libhdf5 is built without thread safety: every call into the back-end,
// including closing files, holds this lock (recursive: a back-end call
// never re-enters, but a table's owner may be released inside one).
std::recursive_mutex& hdf5Lock()
{
    static std::recursive_mutex m;
    return m;
}

using Guard = std::lock_guard<std::recursive_mutex>;

template <typename Backend>
std::shared_ptr<Backend> lockedOnClose(std::unique_ptr<Backend> b)
{
    return std::shared_ptr<Backend>(b.release(), [](Backend* p) {
        const Guard g(hdf5Lock());
        delete p;
    });
}

template <typename T>
Table<T> tableOf(detail::RawTable raw)
{
    return Table<T>(std::move(raw.owner), static_cast<const T*>(raw.data), raw.rows, raw.cols);
}

}  // namespace

ModelWriter::ModelWriter(std::unique_ptr<detail::WriterBackend> impl) : impl_(std::move(impl)) {}
ModelWriter::ModelWriter(ModelWriter&&) noexcept = default;
ModelWriter& ModelWriter::operator=(ModelWriter&& o) noexcept
{
    const Guard g(hdf5Lock());
    impl_ = std::move(o.impl_);
    return *this;
}
ModelWriter::~ModelWriter()
{
    const Guard g(hdf5Lock());
    impl_.reset();
}

ModelWriter ModelWriter::create(const std::string& path, const std::string& modelId)
{
    const Guard g(hdf5Lock());
    return ModelWriter(detail::backend().createWriter(path, modelId));
}

ModelWriter ModelWriter::update(const std::string& path)
{
    const Guard g(hdf5Lock());
    return ModelWriter(detail::backend().updateWriter(path));
}

void ModelWriter::resetGroup(const std::string& group)
{
    if (group.empty() || group[0] != '/' || group == "/")
        throw InvalidArgument("model group paths are absolute and not the root: '" + group + "'");
    const Guard g(hdf5Lock());
    impl_->resetGroup(group);
}

void ModelWriter::writeInt8Matrix(const std::string& path, const Int8Rows& m)
{
    const Guard g(hdf5Lock());
    impl_->writeInt8Matrix(path, m);
}

void ModelWriter::writeFloat16Matrix(const std::string& path, const Eigen::MatrixXf& m)
{
    const Guard g(hdf5Lock());
    impl_->writeFloat16Matrix(path, m);
}

void ModelWriter::copyGroup(const std::string& sourceFile, const std::string& group)
{
    const Guard g(hdf5Lock());
    impl_->copyGroup(sourceFile, group);
}

void ModelWriter::writeMatrix(const std::string& path, const Eigen::MatrixXd& m, bool asFloat32)
{
    const Guard g(hdf5Lock());
    impl_->writeMatrix(path, m, asFloat32);
}

void ModelWriter::writeVector(const std::string& path, const Eigen::VectorXd& v, bool asFloat32)
{
    const Guard g(hdf5Lock());
    impl_->writeVector(path, v, asFloat32);
}

void ModelWriter::writeIntVector(const std::string& path, const std::vector<int>& v)
{
    const Guard g(hdf5Lock());
    impl_->writeIntVector(path, v);
}

void ModelWriter::setAttribute(const std::string& object, const std::string& name, const std::string& value)
{
    const Guard g(hdf5Lock());
    impl_->setAttribute(object, name, value);
}

void ModelWriter::setAttribute(const std::string& object, const std::string& name, double value)
{
    const Guard g(hdf5Lock());
    impl_->setAttribute(object, name, value);
}

void ModelWriter::setAttribute(const std::string& object, const std::string& name, std::int64_t value)
{
    const Guard g(hdf5Lock());
    impl_->setAttribute(object, name, value);
}

const std::string& ModelWriter::modelId() const { return impl_->modelId(); }

void ModelWriter::commit()
{
    const Guard g(hdf5Lock());
    impl_->commit();
}

ModelReader::ModelReader(const std::string& path)
{
    const Guard g(hdf5Lock());
    impl_ = lockedOnClose(detail::backend().openReader(path));
}
ModelReader::ModelReader(const ModelReader&) = default;
ModelReader::ModelReader(ModelReader&&) noexcept = default;
ModelReader& ModelReader::operator=(const ModelReader&) = default;
ModelReader::~ModelReader() = default;  // the last copy's deleter takes the lock

const std::string& ModelReader::path() const { return impl_->path(); }
const std::string& ModelReader::modelId() const { return impl_->modelId(); }
int ModelReader::formatVersion() const { return impl_->formatVersion(); }

bool ModelReader::has(const std::string& path) const
{
    const Guard g(hdf5Lock());
    return impl_->has(path);
}

void ModelReader::require(const std::string& group) const
{
    if (!has(group))
        throw FormatError(withPath(path(), "the model has no " + group + " group (was this stage built into it?)"));
}

std::vector<std::string> ModelReader::children(const std::string& group) const
{
    require(group);
    const Guard g(hdf5Lock());
    return impl_->children(group);
}

Eigen::MatrixXd ModelReader::readMatrix(const std::string& path, int rows, int cols) const
{
    const Guard g(hdf5Lock());
    return impl_->readMatrix(path, rows, cols);
}

Int8Rows ModelReader::readInt8Matrix(const std::string& path, int rows, int cols) const
{
    const Guard g(hdf5Lock());
    return impl_->readInt8Matrix(path, rows, cols);
}

Eigen::MatrixXf ModelReader::readMatrixFloat(const std::string& path, int rows, int cols) const
{
    const Guard g(hdf5Lock());
    return impl_->readMatrixFloat(path, rows, cols);
}

Eigen::VectorXd ModelReader::readVector(const std::string& path, int size) const
{
    const Guard g(hdf5Lock());
    return impl_->readVector(path, size);
}

std::vector<int> ModelReader::readIntVector(const std::string& path) const
{
    const Guard g(hdf5Lock());
    return impl_->readIntVector(path);
}

FloatTable ModelReader::floatTable(const std::string& path, int rows, int cols) const
{
    const Guard g(hdf5Lock());
    return tableOf<float>(impl_->table(path, detail::TableType::Float32, rows, cols));
}

Int8Table ModelReader::int8Table(const std::string& path, int rows, int cols) const
{
    const Guard g(hdf5Lock());
    return tableOf<std::int8_t>(impl_->table(path, detail::TableType::Int8, rows, cols));
}

HalfTable ModelReader::halfTable(const std::string& path, int rows, int cols) const
{
    const Guard g(hdf5Lock());
    return tableOf<std::uint16_t>(impl_->table(path, detail::TableType::Float16, rows, cols));
}

bool ModelReader::isFloat16(const std::string& path) const
{
    const Guard g(hdf5Lock());
    try {
        impl_->checkTable(path, detail::TableType::Float16, -1, -1);
        return true;
    } catch (const FormatError&) {
        return false;
    }
}

void ModelReader::checkHalfTable(const std::string& path, int rows, int cols) const
{
    const Guard g(hdf5Lock());
    impl_->checkTable(path, detail::TableType::Float16, rows, cols);
}

void ModelReader::checkFloatTable(const std::string& path, int rows, int cols) const
{
    const Guard g(hdf5Lock());
    impl_->checkTable(path, detail::TableType::Float32, rows, cols);
}

void ModelReader::checkInt8Table(const std::string& path, int rows, int cols) const
{
    const Guard g(hdf5Lock());
    impl_->checkTable(path, detail::TableType::Int8, rows, cols);
}

std::string ModelReader::stringAttribute(const std::string& object, const std::string& name) const
{
    const Guard g(hdf5Lock());
    return impl_->stringAttribute(object, name);
}

double ModelReader::doubleAttribute(const std::string& object, const std::string& name) const
{
    const Guard g(hdf5Lock());
    return impl_->doubleAttribute(object, name);
}

std::int64_t ModelReader::intAttribute(const std::string& object, const std::string& name) const
{
    const Guard g(hdf5Lock());
    return impl_->intAttribute(object, name);
}

bool ModelReader::hasAttribute(const std::string& object, const std::string& name) const
{
    const Guard g(hdf5Lock());
    return impl_->hasAttribute(object, name);
}

}  // namespace hf::io
