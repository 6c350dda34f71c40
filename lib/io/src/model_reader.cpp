// The HDF5 back-end of ModelReader (in the libhierface-hdf5.so module).
#include "file_mapping.hpp"
#include "hdf5_handle.hpp"
#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"
#include "model_backend.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <vector>

namespace hf::io::detail {

namespace {

class Hdf5Reader final : public ReaderBackend {
public:
    explicit Hdf5Reader(const std::string& path);

    const std::string& path() const override { return fileName_; }
    const std::string& modelId() const override { return modelId_; }
    int formatVersion() const override { return version_; }
    bool has(const std::string& path) const override { return objectExists(file_, path); }
    std::vector<std::string> children(const std::string& group) const override;
    Eigen::MatrixXd readMatrix(const std::string& path, int rows, int cols) const override;
    Eigen::MatrixXf readMatrixFloat(const std::string& path, int rows, int cols) const override;
    Int8Rows readInt8Matrix(const std::string& path, int rows, int cols) const override;
    RawTable table(const std::string& path, TableType type, int rows, int cols) const override;
    void checkTable(const std::string& path, TableType type, int rows, int cols) const override;
    Eigen::VectorXd readVector(const std::string& path, int size) const override;
    std::vector<int> readIntVector(const std::string& path) const override;
    std::string stringAttribute(const std::string& object, const std::string& name) const override;
    double doubleAttribute(const std::string& object, const std::string& name) const override;
    std::int64_t intAttribute(const std::string& object, const std::string& name) const override;
    bool hasAttribute(const std::string& object, const std::string& name) const override;

private:
    std::string fileName_;
    std::string modelId_;
    int version_ = 0;
    Handle file_;
    // The whole file mapped read-only, on the first table that can use it.
    mutable std::once_flag mapOnce_;
    mutable std::shared_ptr<const FileMapping> mapping_;

    // Where the dataset's values lie in the file when they can be used in
    // place: contiguous, unfiltered, allocated, little-endian (as this
    // host), inside the file. -1 otherwise.
    std::int64_t mappableOffset(hid_t ds, hid_t type, hsize_t bytes) const;
    Handle openTable(const std::string& path, TableType kind, int rows, int cols, std::vector<hsize_t>& dims) const;

    Handle openDataset(const std::string& name, std::vector<hsize_t>& dims) const
    {
        if (!objectExists(file_, name))
            throw FormatError(withPath(fileName_, "dataset " + name + " is missing"));
        Handle ds(check(H5Dopen2(file_, name.c_str(), H5P_DEFAULT), fileName_, "cannot open dataset " + name),
                  H5Dclose);
        Handle space(H5Dget_space(ds), H5Sclose);
        const int rank = H5Sget_simple_extent_ndims(space);
        if (rank < 0) throw FormatError(withPath(fileName_, "dataset " + name + " is damaged"));
        dims.assign(static_cast<size_t>(rank), 0);
        H5Sget_simple_extent_dims(space, dims.data(), nullptr);
        checkPlausibleSize(ds, dims, name);
        return ds;
    }

    // A damaged header can announce any shape; refuse shapes the stored bytes
    // cannot hold before allocating memory for them (found by fuzzing).
    void checkPlausibleSize(hid_t ds, const std::vector<hsize_t>& dims, const std::string& name) const
    {
        constexpr hsize_t kMaxValues = hsize_t{1} << 31;
        hsize_t total = 1;
        for (hsize_t d : dims) {
            if (d != 0 && total > kMaxValues / d)
                throw FormatError(withPath(fileName_, "dataset " + name + " has an implausible size (damaged file?)"));
            total *= d;
        }
        if (total == 0) return;
        Handle type(H5Dget_type(ds), H5Tclose);
        const hsize_t valueBytes = std::max<size_t>(1, H5Tget_size(type));
        const hsize_t stored = H5Dget_storage_size(ds);
        Handle dcpl(H5Dget_create_plist(ds), H5Pclose);
        const bool filtered = dcpl.valid() && H5Pget_nfilters(dcpl) > 0;
        // deflate cannot shrink data by more than about 1032:1.
        const hsize_t maxBytes = filtered ? stored * 1100 : stored;
        if (total * valueBytes > maxBytes)
            throw FormatError(withPath(fileName_, "dataset " + name + " announces more data than the file holds "
                                              "(damaged or truncated file)"));
    }

    template <typename T>
    T readScalarAttribute(const std::string& object, const std::string& name, hid_t memType,
                          H5T_class_t wantClass) const
    {
        const std::string where = object + "@" + name;
        if (!objectExists(file_, object) || H5Aexists_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT) <= 0)
            throw FormatError(withPath(fileName_, "attribute " + where + " is missing"));
        Handle attr(check(H5Aopen_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT), fileName_,
                          "cannot open attribute " + where),
                    H5Aclose);
        Handle type(H5Aget_type(attr), H5Tclose);
        const H5T_class_t cls = H5Tget_class(type);
        if (cls != H5T_INTEGER && cls != H5T_FLOAT)
            throw FormatError(withPath(fileName_, "attribute " + where + " is not a number"));
        if (wantClass == H5T_INTEGER && cls != H5T_INTEGER)
            throw FormatError(withPath(fileName_, "attribute " + where + " is not an integer"));
        Handle space(H5Aget_space(attr), H5Sclose);
        if (H5Sget_simple_extent_npoints(space) != 1)
            throw FormatError(withPath(fileName_, "attribute " + where + " is not a single value"));
        T value{};
        check(H5Aread(attr, memType, &value), fileName_, "cannot read attribute " + where);
        return value;
    }
};

// Reads the HDF5 superblock ourselves before libhdf5 parses anything.
// hierface writes superblock version >= 2, whose metadata is checksummed;
// older versions have no checksums and libhdf5 1.10 can overrun buffers on
// damaged ones, so they are refused here (no model of ours uses them).
void checkSuperblock(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(withPath(path, "cannot read model file"));
    static const char kSignature[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
    // The superblock sits at offset 0, 512, 1024, 2048, ... (user block).
    char buf[9];
    for (std::streamoff offset = 0; offset <= (std::streamoff{1} << 20); offset = offset ? offset * 2 : 512) {
        in.clear();
        in.seekg(offset);
        if (!in.read(buf, 9)) break;
        if (std::memcmp(buf, kSignature, 8) != 0) continue;
        const int version = static_cast<unsigned char>(buf[8]);
        if (version < 2)
            throw FormatError(withPath(path, "not a hierface model (HDF5 file in the pre-1.8 format, version " +
                                                 std::to_string(version) + ")"));
        return;
    }
    throw FormatError(withPath(path, "not a hierface model (not an HDF5 file)"));
}

Hdf5Reader::Hdf5Reader(const std::string& path) : fileName_(path)
{
    silenceHdf5Errors();
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw IoError(withPath(path, "model file not found"));
    if (!std::filesystem::is_regular_file(path, ec)) throw IoError(withPath(path, "is not a file"));
    checkSuperblock(path);
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) throw FormatError(withPath(path, "model file is damaged or truncated"));
    file_ = Handle(f, H5Fclose);

    if (H5Aexists(f, "magic") <= 0 || readStringAttribute(f, "/", "magic", path) != kModelMagic)
        throw FormatError(withPath(path, "not a hierface model (HDF5 file without the hierface-model magic)"));
    const auto version = readScalarAttribute<std::int64_t>("/", "format_version", H5T_NATIVE_INT64, H5T_INTEGER);
    // One explicit branch per format version we know how to read.
    switch (version) {
    case 1:
        break;
    default:
        throw FormatError(withPath(path, "model format version " + std::to_string(version) +
                                             " is not supported by this build (it reads version " +
                                             std::to_string(kModelFormatVersion) +
                                             "); rebuild the model or upgrade hierface"));
    }
    version_ = static_cast<int>(version);
    modelId_ = readStringAttribute(f, "/", "model_id", path);
}

std::vector<std::string> Hdf5Reader::children(const std::string& group) const
{
    Handle g(check(H5Gopen2(file_, group.c_str(), H5P_DEFAULT), fileName_, "cannot open group " + group), H5Gclose);
    H5G_info_t info;
    check(H5Gget_info(g, &info), fileName_, "cannot list group " + group);
    std::vector<std::string> names;
    for (hsize_t i = 0; i < info.nlinks; ++i) {
        const ssize_t n = H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
        if (n < 0) continue;
        std::string name(static_cast<size_t>(n), '\0');
        H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size() + 1, H5P_DEFAULT);
        names.push_back(name);
    }
    return names;
}

// A matrix's shape against the expected one (-1 = any).
void checkMatrixShape(const std::vector<hsize_t>& dims, const std::string& file, const std::string& path, int rows, int cols)
{
    const auto r = static_cast<Eigen::Index>(dims[0]), c = static_cast<Eigen::Index>(dims[1]);
    if ((rows >= 0 && r != rows) || (cols >= 0 && c != cols))
        throw FormatError(withPath(file, "dataset " + path + " is " + std::to_string(r) + "x" + std::to_string(c) + " but " +
                                             (rows >= 0 ? std::to_string(rows) : std::string("any")) + "x" +
                                             (cols >= 0 ? std::to_string(cols) : std::string("any")) + " was expected"));
}

// Reads a 2-D dataset as row-major Scalar values (memType) after checking
// its shape against the expected one (-1 = any).
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> readMatrixAs(hid_t ds, const std::vector<hsize_t>& dims,
                                                                   const std::string& file, const std::string& path,
                                                                   int rows, int cols, hid_t memType)
{
    if (dims.size() != 2)
        throw FormatError(withPath(file, "dataset " + path + " should be a matrix but has " +
                                             std::to_string(dims.size()) + " dimensions"));
    checkMatrixShape(dims, file, path, rows, cols);
    const auto r = static_cast<Eigen::Index>(dims[0]), c = static_cast<Eigen::Index>(dims[1]);
    Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm(r, c);
    if (r * c > 0)
        check(H5Dread(ds, memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, rm.data()), file,
              "cannot read dataset " + path + " (damaged or truncated file)");
    return rm;
}

Eigen::MatrixXd Hdf5Reader::readMatrix(const std::string& path, int rows, int cols) const
{
    std::vector<hsize_t> dims;
    Handle ds = openDataset(path, dims);
    // float32 on disk (texture bases): read as float and widen in Eigen,
    // several times faster than libhdf5's own float-to-double conversion.
    Handle type(H5Dget_type(ds), H5Tclose);
    if (H5Tget_class(type) == H5T_FLOAT && H5Tget_size(type) == 4)
        return readMatrixAs<float>(ds, dims, fileName_, path, rows, cols, H5T_NATIVE_FLOAT).cast<double>();
    return readMatrixAs<double>(ds, dims, fileName_, path, rows, cols, H5T_NATIVE_DOUBLE);
}

Eigen::MatrixXf Hdf5Reader::readMatrixFloat(const std::string& path, int rows, int cols) const
{
    std::vector<hsize_t> dims;
    Handle ds = openDataset(path, dims);
    return readMatrixAs<float>(ds, dims, fileName_, path, rows, cols, H5T_NATIVE_FLOAT);
}

Int8Rows Hdf5Reader::readInt8Matrix(const std::string& path, int rows, int cols) const
{
    std::vector<hsize_t> dims;
    Handle ds = openDataset(path, dims);
    Handle type(H5Dget_type(ds), H5Tclose);
    if (H5Tget_class(type) != H5T_INTEGER || H5Tget_size(type) != 1)
        throw FormatError(withPath(fileName_, "dataset " + path + " should hold 8-bit integers"));
    return readMatrixAs<std::int8_t>(ds, dims, fileName_, path, rows, cols, H5T_NATIVE_SCHAR);
}

std::int64_t Hdf5Reader::mappableOffset(hid_t ds, hid_t type, hsize_t bytes) const
{
    static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "mapped tables assume a little-endian host");
    if (H5Tget_size(type) > 1 && H5Tget_order(type) != H5T_ORDER_LE) return -1;
    Handle dcpl(H5Dget_create_plist(ds), H5Pclose);
    if (!dcpl.valid() || H5Pget_layout(dcpl) != H5D_CONTIGUOUS || H5Pget_nfilters(dcpl) != 0) return -1;
    const haddr_t offset = H5Dget_offset(ds);
    // Values must be aligned to their size to be used in place (files
    // written before issue 12 did not align their datasets: those are read).
    if (offset == HADDR_UNDEF || offset % H5Tget_size(type) != 0) return -1;
    std::call_once(mapOnce_, [&] {
        void* handle = nullptr;
        check(H5Fget_vfd_handle(file_, H5P_DEFAULT, &handle), fileName_, "cannot find the model file's descriptor");
        mapping_ = FileMapping::map(*static_cast<int*>(handle), fileName_);
    });
    if (offset > mapping_->size() || bytes > mapping_->size() - offset)
        throw FormatError(withPath(fileName_, "a dataset lies beyond the end of the file (truncated file)"));
    return static_cast<std::int64_t>(offset);
}

// Opens a table's dataset and checks its header (shape and element type).
Handle Hdf5Reader::openTable(const std::string& path, TableType kind, int rows, int cols, std::vector<hsize_t>& dims) const
{
    Handle ds = openDataset(path, dims);
    if (dims.size() != 2)
        throw FormatError(withPath(fileName_, "dataset " + path + " should be a matrix but has " +
                                                  std::to_string(dims.size()) + " dimensions"));
    checkMatrixShape(dims, fileName_, path, rows, cols);
    Handle type(H5Dget_type(ds), H5Tclose);
    const H5T_class_t cls = H5Tget_class(type);
    if (kind == TableType::Int8 && (cls != H5T_INTEGER || H5Tget_size(type) != 1 || H5Tget_sign(type) != H5T_SGN_2))
        throw FormatError(withPath(fileName_, "dataset " + path + " should hold signed 8-bit integers"));
    if (kind == TableType::Float32 && cls != H5T_FLOAT && cls != H5T_INTEGER)
        throw FormatError(withPath(fileName_, "dataset " + path + " should hold numbers"));
    if (kind == TableType::Float16 && !isFloat16(type))
        throw FormatError(withPath(fileName_, "dataset " + path + " should hold IEEE float16 values"));
    return ds;
}

void Hdf5Reader::checkTable(const std::string& path, TableType kind, int rows, int cols) const
{
    std::vector<hsize_t> dims;
    openTable(path, kind, rows, cols, dims);
}

RawTable Hdf5Reader::table(const std::string& path, TableType kind, int rows, int cols) const
{
    std::vector<hsize_t> dims;
    Handle ds = openTable(path, kind, rows, cols, dims);
    RawTable t;
    t.rows = static_cast<Eigen::Index>(dims[0]);
    t.cols = static_cast<Eigen::Index>(dims[1]);
    Handle type(H5Dget_type(ds), H5Tclose);
    const H5T_class_t cls = H5Tget_class(type);
    const size_t size = H5Tget_size(type);
    const bool isFloat32 = cls == H5T_FLOAT && size == 4, isInt8 = cls == H5T_INTEGER && size == 1;
    const size_t valueBytes = kind == TableType::Int8 ? 1 : kind == TableType::Float16 ? 2 : 4;
    const hsize_t bytes = dims[0] * dims[1] * valueBytes;
    if (bytes == 0) return t;
    const Handle half = kind == TableType::Float16 ? float16Type() : Handle();
    const hid_t memType = kind == TableType::Int8 ? H5T_NATIVE_SCHAR : kind == TableType::Float16 ? half.get() : H5T_NATIVE_FLOAT;
    // (openTable made sure a float16 table is stored as float16.)
    const bool sameType = kind == TableType::Int8 ? isInt8 : kind == TableType::Float16 ? true : isFloat32;
    const std::int64_t offset = sameType ? mappableOffset(ds, type, bytes) : -1;
    if (offset >= 0) {
        const unsigned char* at = mapping_->data() + offset;
        // Check the mapping against libhdf5's own reading of the first row,
        // so a layout we misread fails here rather than rendering garbage.
        std::vector<unsigned char> first(static_cast<size_t>(dims[1]) * valueBytes);
        Handle space(H5Dget_space(ds), H5Sclose);
        const hsize_t start[2] = {0, 0}, count[2] = {1, dims[1]};
        check(H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr), fileName_,
              "cannot select in dataset " + path);
        Handle mem(H5Screate_simple(2, count, nullptr), H5Sclose);
        check(H5Dread(ds, memType, mem, space, H5P_DEFAULT, first.data()), fileName_,
              "cannot read dataset " + path + " (damaged or truncated file)");
        if (std::memcmp(first.data(), at, first.size()) != 0)
            throw FormatError(withPath(fileName_, "dataset " + path + " is not where its header says (damaged file)"));
        t.owner = mapping_;
        t.data = at;
        t.mapped = true;
        return t;
    }
    // Chunked, compressed or of another type: one read into our own buffer,
    // converted by libhdf5 when the stored type differs.
    auto buffer = std::shared_ptr<unsigned char[]>(new unsigned char[bytes]);
    check(H5Dread(ds, memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.get()), fileName_,
          "cannot read dataset " + path + " (damaged or truncated file)");
    t.data = buffer.get();
    t.owner = std::move(buffer);
    return t;
}

Eigen::VectorXd Hdf5Reader::readVector(const std::string& path, int size) const
{
    std::vector<hsize_t> dims;
    Handle ds = openDataset(path, dims);
    if (dims.size() != 1)
        throw FormatError(withPath(fileName_, "dataset " + path + " should be a vector but has " +
                                                    std::to_string(dims.size()) + " dimensions"));
    const auto n = static_cast<Eigen::Index>(dims[0]);
    if (size >= 0 && n != size)
        throw FormatError(withPath(fileName_, "dataset " + path + " has " + std::to_string(n) +
                                                    " values but " + std::to_string(size) + " were expected"));
    Eigen::VectorXd v(n);
    if (n > 0)
        check(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), fileName_,
              "cannot read dataset " + path + " (damaged or truncated file)");
    return v;
}

std::vector<int> Hdf5Reader::readIntVector(const std::string& path) const
{
    std::vector<hsize_t> dims;
    Handle ds = openDataset(path, dims);
    if (dims.size() != 1)
        throw FormatError(withPath(fileName_, "dataset " + path + " should be a list of integers"));
    Handle type(H5Dget_type(ds), H5Tclose);
    if (H5Tget_class(type) != H5T_INTEGER)
        throw FormatError(withPath(fileName_, "dataset " + path + " should hold integers"));
    std::vector<int> v(dims[0]);
    if (!v.empty())
        check(H5Dread(ds, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), fileName_,
              "cannot read dataset " + path + " (damaged or truncated file)");
    return v;
}

std::string Hdf5Reader::stringAttribute(const std::string& object, const std::string& name) const
{
    return readStringAttribute(file_, object, name, fileName_);
}

double Hdf5Reader::doubleAttribute(const std::string& object, const std::string& name) const
{
    return readScalarAttribute<double>(object, name, H5T_NATIVE_DOUBLE, H5T_FLOAT);
}

std::int64_t Hdf5Reader::intAttribute(const std::string& object, const std::string& name) const
{
    return readScalarAttribute<std::int64_t>(object, name, H5T_NATIVE_INT64, H5T_INTEGER);
}

bool Hdf5Reader::hasAttribute(const std::string& object, const std::string& name) const
{
    return objectExists(file_, object) && H5Aexists_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

}  // namespace

std::unique_ptr<ReaderBackend> openHdf5Reader(const std::string& path)
{
    return std::make_unique<Hdf5Reader>(path);
}

}  // namespace hf::io::detail
