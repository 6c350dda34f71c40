// Block-wise PCA (thesis Appendix A.1.3): fit each block of blockSize
// samples on its own, merge it into the running model, forget the block.
#include "hierface/core/error.hpp"
#include "hierface/stats/pca.hpp"
#include "pca_internal.hpp"

#include <algorithm>
#include <string>
#include <utility>

namespace hf::stats {

BlockPcaBuilder::BlockPcaBuilder(int dims, const PcaOptions& options)
    : dims_(dims), options_(options)
{
    if (dims < 1)
        throw InvalidArgument("BlockPcaBuilder dimension " + std::to_string(dims) +
                              " must be at least 1.");
    detail::validateOptions(options);
}

void BlockPcaBuilder::add(const Eigen::Ref<const Eigen::MatrixXd>& samples)
{
    if (samples.rows() != dims_)
        throw InvalidArgument("BlockPcaBuilder expects " + std::to_string(dims_) +
                              "-dimensional samples, got " + std::to_string(samples.rows()) +
                              ".");
    detail::validateFinite(samples, "the samples added to BlockPcaBuilder");
    if (block_.cols() != options_.blockSize) block_.resize(dims_, options_.blockSize);
    Eigen::Index done = 0;
    while (done < samples.cols()) {
        const Eigen::Index take =
            std::min<Eigen::Index>(options_.blockSize - filled_, samples.cols() - done);
        block_.middleCols(filled_, take) = samples.middleCols(done, take);
        filled_ += static_cast<int>(take);
        done += take;
        if (filled_ == options_.blockSize) flushBlock();
    }
}

std::int64_t BlockPcaBuilder::count() const
{
    return (haveModel_ ? model_.count() : 0) + filled_;
}

void BlockPcaBuilder::flushBlock()
{
    if (filled_ == 0) return;
    const int cap = options_.maxWorkingModes > 0 ? options_.maxWorkingModes : options_.blockSize;
    detail::Eigenspace block;
    if (filled_ == 1) {
        // One sample: its own mean and no spread; the merge picks it up via d.
        block.mean = block_.col(0);
        block.basis.resize(dims_, 0);
        block.count = 1;
    } else {
        block = detail::eigenspaceOfBlock(block_.leftCols(filled_), options_.workingEnergy, cap);
    }
    filled_ = 0;
    if (!haveModel_) {
        model_ = detail::toModel(std::move(block));
        haveModel_ = true;
        return;
    }
    // The block's samples are in `block` now, so its buffer is the merge's scratch.
    model_ = detail::toModel(detail::mergeEigenspaces(model_, std::move(block),
                                                      options_.workingEnergy, cap, block_));
}

PcaModel BlockPcaBuilder::finish()
{
    if (count() < 2)
        throw DataError("BlockPcaBuilder got " + std::to_string(count()) +
                        " sample(s); PCA needs at least two.");
    flushBlock();
    PcaModel result = model_.truncatedToEnergy(options_.energy, options_.maxModes);
    model_ = PcaModel();
    haveModel_ = false;
    block_.resize(0, 0);
    return result;
}

PcaModel fitPcaBlockwise(const Eigen::MatrixXd& data, const PcaOptions& options)
{
    detail::validateFinite(data, "the PCA data matrix");
    if (data.cols() < 2)
        throw DataError("the PCA data matrix has " + std::to_string(data.cols()) +
                        " sample(s); PCA needs at least two.");
    BlockPcaBuilder builder(static_cast<int>(data.rows()), options);
    builder.add(data);
    return builder.finish();
}

}  // namespace hf::stats
