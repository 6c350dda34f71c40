// Internal: the model container's storage back-end, behind ModelReader and
// ModelWriter. The HDF5 implementation (model_reader.cpp, model_writer.cpp,
// hdf5_handle.cpp, hdf5_backend.cpp) is built as its own module,
// libhierface-hdf5.so, that libhierface loads the first time a model file
// is opened: Debian's libhdf5 brings ~35 libraries (libcurl, GnuTLS,
// Kerberos, LDAP...) whose loading costs every process ~10 ms of CPU, and
// most processes (hierface --help, features of a WAV, an mfcc pipeline
// without a model) never open a model. Not a public header; no HDF5 types.
#pragma once

#include "hierface/io/model_file.hpp"
#include "hierface/io/table.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace hf::io::detail {

// The element types ReaderBackend::table serves.
enum class TableType { Float32, Int8, Float16 };

struct RawTable {
    std::shared_ptr<const void> owner;  // the file mapping, or a heap copy
    const void* data = nullptr;
    Eigen::Index rows = 0, cols = 0;
    bool mapped = false;
};

// The operations of ModelReader (model_file.hpp documents them).
class ReaderBackend {
public:
    virtual ~ReaderBackend() = default;
    virtual const std::string& path() const = 0;
    virtual const std::string& modelId() const = 0;
    virtual int formatVersion() const = 0;
    virtual bool has(const std::string& path) const = 0;
    virtual std::vector<std::string> children(const std::string& group) const = 0;
    virtual Eigen::MatrixXd readMatrix(const std::string& path, int rows, int cols) const = 0;
    virtual Eigen::MatrixXf readMatrixFloat(const std::string& path, int rows, int cols) const = 0;
    virtual Eigen::VectorXd readVector(const std::string& path, int size) const = 0;
    virtual std::vector<int> readIntVector(const std::string& path) const = 0;
    virtual ::hf::io::Int8Rows readInt8Matrix(const std::string& path, int rows, int cols) const = 0;
    // A 2-D dataset of `type` where it lies in the mapped file when it can
    // be (ModelReader::floatTable); `data` points into `owner`.
    virtual RawTable table(const std::string& path, TableType type, int rows, int cols) const = 0;
    // Opens a dataset and checks only its header: a matrix of rows × cols
    // (-1 any) of numbers (TableType::Int8: of 8-bit integers; Float16: of
    // IEEE halfs).
    virtual void checkTable(const std::string& path, TableType type, int rows, int cols) const = 0;
    virtual std::string stringAttribute(const std::string& object, const std::string& name) const = 0;
    virtual double doubleAttribute(const std::string& object, const std::string& name) const = 0;
    virtual std::int64_t intAttribute(const std::string& object, const std::string& name) const = 0;
    virtual bool hasAttribute(const std::string& object, const std::string& name) const = 0;
};

// The operations of ModelWriter (model_file.hpp documents them).
class WriterBackend {
public:
    virtual ~WriterBackend() = default;
    virtual void resetGroup(const std::string& group) = 0;
    virtual void writeMatrix(const std::string& path, const Eigen::MatrixXd& m, bool asFloat32) = 0;
    virtual void writeVector(const std::string& path, const Eigen::VectorXd& v, bool asFloat32) = 0;
    virtual void writeIntVector(const std::string& path, const std::vector<int>& v) = 0;
    virtual void writeInt8Matrix(const std::string& path, const ::hf::io::Int8Rows& m) = 0;
    virtual void writeFloat16Matrix(const std::string& path, const Eigen::MatrixXf& m) = 0;
    virtual void copyGroup(const std::string& sourceFile, const std::string& group) = 0;
    virtual void setAttribute(const std::string& object, const std::string& name, const std::string& value) = 0;
    virtual void setAttribute(const std::string& object, const std::string& name, double value) = 0;
    virtual void setAttribute(const std::string& object, const std::string& name, std::int64_t value) = 0;
    virtual const std::string& modelId() const = 0;
    virtual void commit() = 0;
};

// Bumped whenever the classes above or this table change, so a module from
// another build is refused instead of called through a different layout.
constexpr int kBackendInterface = 3;  // 2: int8 matrices; 3: mapped tables, float16

// What the module hands to libhierface: its factories. They throw the same
// hf::Error types ModelReader and ModelWriter document.
struct Backend {
    int interfaceVersion = kBackendInterface;
    std::unique_ptr<ReaderBackend> (*openReader)(const std::string& path) = nullptr;
    std::unique_ptr<WriterBackend> (*createWriter)(const std::string& path, const std::string& modelId) = nullptr;
    std::unique_ptr<WriterBackend> (*updateWriter)(const std::string& path) = nullptr;
};

// The back-end, loaded on first use (once per process, thread-safe).
// Throws hf::IoError naming the module when it cannot be found or loaded.
const Backend& backend();

// Implemented in the module.
std::unique_ptr<ReaderBackend> openHdf5Reader(const std::string& path);
std::unique_ptr<WriterBackend> createHdf5Writer(const std::string& path, const std::string& modelId);
std::unique_ptr<WriterBackend> updateHdf5Writer(const std::string& path);

}  // namespace hf::io::detail

// The module's one exported symbol (C linkage, so dlsym finds it by name).
extern "C" const hf::io::detail::Backend* hf_io_hdf5_backend();
