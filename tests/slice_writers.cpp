// GDCM and libtiff writers for slice_writers.h.
#include "slice_writers.h"

#include <gdcmAttribute.h>
#include <gdcmImage.h>
#include <gdcmImageChangeTransferSyntax.h>
#include <gdcmImageWriter.h>
#include <gdcmReader.h>
#include <gdcmTrace.h>
#include <gdcmWriter.h>
#include <gdcmUIDGenerator.h>
#include <gtest/gtest.h>
#include <tiffio.h>

#include <cstring>

namespace voltex::test {

void write_dicom_slice(const std::string& path, const DicomSliceSpec& s) {
    gdcm::Trace::SetWarning(false);  // GDCM's notes on what it fills in by default
    gdcm::SmartPointer<gdcm::Image> image = new gdcm::Image;
    image->SetNumberOfDimensions(2);
    image->SetDimension(0, s.columns);
    image->SetDimension(1, s.rows);
    const auto bits = static_cast<unsigned short>(s.bits_allocated);
    const auto stored = static_cast<unsigned short>(s.bits_stored);
    image->SetPixelFormat(gdcm::PixelFormat(static_cast<unsigned short>(s.samples), bits, stored,
                                            static_cast<unsigned short>(stored - 1), s.is_signed ? 1 : 0));
    image->SetPhotometricInterpretation(s.samples == 3 ? gdcm::PhotometricInterpretation::RGB
                                                       : gdcm::PhotometricInterpretation::MONOCHROME2);
    image->SetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
    image->SetOrigin(s.position.data());
    image->SetDirectionCosines(s.orientation.data());
    image->SetSpacing(0, s.pixel_spacing[1]);
    image->SetSpacing(1, s.pixel_spacing[0]);
    image->SetSpacing(2, 1.0);
    image->SetIntercept(s.intercept);
    image->SetSlope(s.slope);

    const std::size_t bytes_per = std::size_t(s.bits_allocated) / 8;
    std::vector<char> buffer(s.stored.size() * bytes_per);
    for (std::size_t i = 0; i < s.stored.size(); ++i) {
        const auto v = static_cast<uint32_t>(s.stored[i]);
        for (std::size_t b = 0; b < bytes_per; ++b) buffer[i * bytes_per + b] = static_cast<char>(v >> (8 * b));
    }
    gdcm::DataElement pixels(gdcm::Tag(0x7FE0, 0x0010));
    pixels.SetByteValue(buffer.data(), gdcm::VL(uint32_t(buffer.size())));
    pixels.SetVR(bits == 8 ? gdcm::VR::OB : gdcm::VR::OW);
    image->SetDataElement(pixels);

    gdcm::ImageWriter writer;
    const gdcm::TransferSyntax::TSType ts = gdcm::TransferSyntax::GetTSType(s.transfer_syntax.c_str());
    gdcm::ImageChangeTransferSyntax change;
    if (ts != gdcm::TransferSyntax::ExplicitVRLittleEndian) {
        change.SetTransferSyntax(ts);
        change.SetInput(*image);
        ASSERT_TRUE(change.Change()) << "GDCM cannot change to " << s.transfer_syntax;
        writer.SetImage(change.GetOutput());
    } else {
        writer.SetImage(*image);
    }

    gdcm::DataSet& ds = writer.GetFile().GetDataSet();
    gdcm::UIDGenerator uids;
    gdcm::Attribute<0x0008, 0x0016> sop_class{"1.2.840.10008.5.1.4.1.1.2"};  // CT Image Storage
    gdcm::Attribute<0x0008, 0x0018> sop_instance{uids.Generate()};
    gdcm::Attribute<0x0020, 0x000D> study{"1.2.826.0.1.3680043.2.1125.9"};
    gdcm::Attribute<0x0020, 0x000E> series{s.series_uid.c_str()};
    gdcm::Attribute<0x0008, 0x0060> modality{"CT"};
    gdcm::Attribute<0x0008, 0x103E> description{s.series_description.c_str()};
    gdcm::Attribute<0x0020, 0x0011> series_number{s.series_number};
    gdcm::Attribute<0x0020, 0x0013> instance_number{s.instance_number};
    ds.Replace(sop_class.GetAsDataElement());
    ds.Replace(sop_instance.GetAsDataElement());
    ds.Replace(study.GetAsDataElement());
    ds.Replace(series.GetAsDataElement());
    ds.Replace(modality.GetAsDataElement());
    ds.Replace(description.GetAsDataElement());
    ds.Replace(series_number.GetAsDataElement());
    ds.Replace(instance_number.GetAsDataElement());
    writer.SetFileName(path.c_str());
    ASSERT_TRUE(writer.Write()) << "GDCM cannot write " << path;

    // ImageWriter writes a 2D image's ImagePositionPatient with z = 0 (and a 3D one as an
    // enhanced multi-frame file), so the position, and any edit, go in afterwards.
    gdcm::Reader reader;
    reader.SetFileName(path.c_str());
    ASSERT_TRUE(reader.Read()) << path;
    gdcm::DataSet& out = reader.GetFile().GetDataSet();
    gdcm::Attribute<0x0020, 0x0032> position;
    for (unsigned i = 0; i < 3; ++i) position.SetValue(s.position[i], i);
    out.Replace(position.GetAsDataElement());
    if (s.edit) s.edit(out);
    gdcm::Writer rewrite;
    rewrite.SetFile(reader.GetFile());
    rewrite.SetFileName(path.c_str());
    ASSERT_TRUE(rewrite.Write()) << "GDCM cannot write " << path;
}

void write_tiff(const std::string& path, const std::vector<TiffPage>& pages, const TiffOptions& o) {
    TIFF* tif = TIFFOpen(path.c_str(), "w");
    ASSERT_NE(tif, nullptr) << path;
    for (const TiffPage& p : pages) {
        TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, p.width);
        TIFFSetField(tif, TIFFTAG_IMAGELENGTH, p.height);
        TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, uint16_t(p.samples));
        TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, uint16_t(p.bits));
        TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, uint16_t(p.sample_format));
        TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, uint16_t(p.samples == 3 ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK));
        TIFFSetField(tif, TIFFTAG_PLANARCONFIG, uint16_t(PLANARCONFIG_CONTIG));
        TIFFSetField(tif, TIFFTAG_COMPRESSION, uint16_t(o.compression));
        if (pages.size() > 1) TIFFSetField(tif, TIFFTAG_SUBFILETYPE, uint32_t(FILETYPE_PAGE));
        const std::size_t sample = std::size_t(p.bits) / 8;
        const std::size_t row_samples = std::size_t(p.width) * std::size_t(p.samples);
        auto encode = [&](double v, uint8_t* dst) {
            if (p.bits == 8 && p.sample_format == 2) { auto x = static_cast<int8_t>(v); std::memcpy(dst, &x, 1); }
            else if (p.bits == 8) { auto x = static_cast<uint8_t>(v); std::memcpy(dst, &x, 1); }
            else if (p.bits == 16 && p.sample_format == 2) { auto x = static_cast<int16_t>(v); std::memcpy(dst, &x, 2); }
            else if (p.bits == 16) { auto x = static_cast<uint16_t>(v); std::memcpy(dst, &x, 2); }
            else { auto x = static_cast<float>(v); std::memcpy(dst, &x, 4); }
        };
        if (o.tile == 0) {
            TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, uint32_t(3));  // several strips per page
            std::vector<uint8_t> row(row_samples * sample);
            for (uint32_t y = 0; y < p.height; ++y) {
                for (std::size_t x = 0; x < row_samples; ++x) encode(p.values[y * row_samples + x], &row[x * sample]);
                ASSERT_GE(TIFFWriteScanline(tif, row.data(), y, 0), 0) << path;
            }
        } else {
            TIFFSetField(tif, TIFFTAG_TILEWIDTH, o.tile);
            TIFFSetField(tif, TIFFTAG_TILELENGTH, o.tile);
            std::vector<uint8_t> tile(std::size_t(o.tile) * o.tile * p.samples * sample);
            for (uint32_t ty = 0; ty < p.height; ty += o.tile) {
                for (uint32_t tx = 0; tx < p.width; tx += o.tile) {
                    std::fill(tile.begin(), tile.end(), uint8_t(0));
                    for (uint32_t y = ty; y < std::min(p.height, ty + o.tile); ++y) {
                        for (uint32_t x = tx; x < std::min(p.width, tx + o.tile); ++x) {
                            encode(p.values[std::size_t(y) * p.width + x],
                                   &tile[(std::size_t(y - ty) * o.tile + (x - tx)) * sample]);
                        }
                    }
                    ASSERT_GE(TIFFWriteTile(tif, tile.data(), tx, ty, 0, 0), 0) << path;
                }
            }
        }
        ASSERT_TRUE(TIFFWriteDirectory(tif)) << path;
    }
    TIFFClose(tif);
}

}  // namespace voltex::test
