// The speaker model container: one versioned HDF5 file (*.hface) holding
// a group per stage (/speech, /tracker, /nodes/<name>, /synth/...).
// docs/file-formats.md describes the layout.
//
// Arrays are stored row-major as doubles (float32 where a writer asks for
// it), with the shape a reader of the file expects: an Eigen matrix with r
// rows and c columns appears in h5py as an array of shape (r, c).
//
// Writing is atomic: ModelWriter works on a temporary file beside the
// target and renames it over the target in commit(); a writer destroyed
// without commit() leaves the target untouched.
//
// The HDF5 code lives in a module of its own (libhierface-hdf5.so, beside
// libhierface) loaded the first time a model is opened, so processes that
// never open one do not load libhdf5 and its ~35 libraries; if the module
// is missing, opening a model throws hf::IoError naming it.
//
// Large tables are mapped, not copied: floatTable / int8Table return views
// of contiguous datasets where they lie in the file (table.hpp), so a
// pipeline reads only the pages it touches.
//
// Thread safety: HDF5 (Debian's serial build) is not thread-safe, so every
// ModelReader and ModelWriter call holds one process-wide lock; readers
// and writers may be used from several threads (lazily loaded tables are
// fetched from streaming threads), one call at a time.
#pragma once

#include "hierface/io/table.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace hf::io {

namespace detail {
class ReaderBackend;
class WriterBackend;
}  // namespace detail

constexpr const char* kModelMagic = "hierface-model";
constexpr int kModelFormatVersion = 1;

// Small integers by the row, as stored (HDF5 int8): quantised tables such
// as the detail layer's residuals (model/detail_layer.hpp).
using Int8Rows = Eigen::Matrix<std::int8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

class ModelWriter {
public:
    // Creates a new model (replacing `path` on commit). A fresh model id is
    // generated unless `modelId` is given.
    static ModelWriter create(const std::string& path, const std::string& modelId = {});
    // Opens an existing model to add or replace groups; everything not
    // touched is kept. The model id is kept.
    static ModelWriter update(const std::string& path);

    ModelWriter(ModelWriter&&) noexcept;
    ModelWriter& operator=(ModelWriter&&) noexcept;
    ~ModelWriter();

    // Removes the group (and everything below) if present, then creates it
    // with its parents. Paths are absolute, e.g. "/nodes/mouth".
    void resetGroup(const std::string& group);

    void writeMatrix(const std::string& path, const Eigen::MatrixXd& m, bool asFloat32 = false);
    void writeVector(const std::string& path, const Eigen::VectorXd& v, bool asFloat32 = false);
    void writeIntVector(const std::string& path, const std::vector<int>& v);
    // Contiguous int8 (never compressed: quantised residuals are noise-like).
    void writeInt8Matrix(const std::string& path, const Int8Rows& m);
    // Contiguous IEEE float16, each value rounded to nearest (half_float.hpp).
    void writeFloat16Matrix(const std::string& path, const Eigen::MatrixXf& m);
    // Copies group `group` (and everything below it) of the model file
    // `sourceFile` into this one, replacing it if present.
    void copyGroup(const std::string& sourceFile, const std::string& group);

    // Attributes on a group (created if missing) or dataset.
    void setAttribute(const std::string& object, const std::string& name, const std::string& value);
    void setAttribute(const std::string& object, const std::string& name, double value);
    void setAttribute(const std::string& object, const std::string& name, std::int64_t value);

    const std::string& modelId() const;

    // Closes the temporary file and renames it over the target.
    void commit();

private:
    explicit ModelWriter(std::unique_ptr<detail::WriterBackend> impl);
    std::unique_ptr<detail::WriterBackend> impl_;
};

class ModelReader {
public:
    // Opens and checks magic and format version. Throws hf::IoError when
    // the file cannot be opened and hf::FormatError when it is not a
    // hierface model, is truncated, or has an unknown version.
    explicit ModelReader(const std::string& path);
    // Copies share the open file, which closes with the last copy (lazily
    // loaded parts of a model keep one).
    ModelReader(const ModelReader&);
    ModelReader(ModelReader&&) noexcept;
    ModelReader& operator=(const ModelReader&);
    ~ModelReader();

    const std::string& path() const;
    const std::string& modelId() const;
    int formatVersion() const;

    bool has(const std::string& path) const;  // group or dataset exists
    // Throws hf::FormatError naming the file and the group when absent.
    void require(const std::string& group) const;
    std::vector<std::string> children(const std::string& group) const;

    // Expected sizes of -1 accept any; otherwise a mismatch throws
    // hf::FormatError naming the dataset and both shapes.
    Eigen::MatrixXd readMatrix(const std::string& path, int rows = -1, int cols = -1) const;
    // The same in single precision, without a double copy (large float32
    // tables: colour look-up rows, per-frame parameters).
    Eigen::MatrixXf readMatrixFloat(const std::string& path, int rows = -1, int cols = -1) const;
    Eigen::VectorXd readVector(const std::string& path, int size = -1) const;
    std::vector<int> readIntVector(const std::string& path) const;
    // An int8 matrix (writeInt8Matrix); other integer or float types are
    // refused with hf::FormatError. Sizes as readMatrix.
    Int8Rows readInt8Matrix(const std::string& path, int rows = -1, int cols = -1) const;
    // A 2-D dataset as a shared read-only table (table.hpp): mapped in place
    // when it is stored contiguous and uncompressed in this type, else read
    // once (float tables convert other number types). Errors as readMatrix;
    // int8Table refuses anything but int8.
    FloatTable floatTable(const std::string& path, int rows = -1, int cols = -1) const;
    Int8Table int8Table(const std::string& path, int rows = -1, int cols = -1) const;
    // Float16 bit patterns of a dataset stored as float16 (others refused).
    HalfTable halfTable(const std::string& path, int rows = -1, int cols = -1) const;
    // Whether a dataset holds float16 values.
    bool isFloat16(const std::string& path) const;
    // The checks of floatTable / int8Table / halfTable that need only the
    // dataset's header (existence, shape, element type), reading no values.
    void checkFloatTable(const std::string& path, int rows = -1, int cols = -1) const;
    void checkInt8Table(const std::string& path, int rows = -1, int cols = -1) const;
    void checkHalfTable(const std::string& path, int rows = -1, int cols = -1) const;

    std::string stringAttribute(const std::string& object, const std::string& name) const;
    double doubleAttribute(const std::string& object, const std::string& name) const;
    std::int64_t intAttribute(const std::string& object, const std::string& name) const;
    bool hasAttribute(const std::string& object, const std::string& name) const;

private:
    std::shared_ptr<detail::ReaderBackend> impl_;
};

}  // namespace hf::io
