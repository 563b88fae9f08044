// loopfield for .NET — the values of the C ABI as .NET types.
using System;

namespace Loopfield
{
    /// <summary>lf_result. Values are fixed once assigned.</summary>
    public enum ResultCode : int
    {
        Ok = 0,
        NullPointer = 1,       // a required handle or pointer is NULL
        InvalidArgument = 2,   // a value is out of its domain (the message names it)
        StructSize = 3,        // an options/info struct's size is not one the library knows
        VersionMismatch = 4,   // the header version is of another major version, or newer
        BufferTooSmall = 5,    // a caller array holds fewer elements than needed
        OutOfRange = 6,        // a frame index outside [0, K)
        Io = 7,                // a file could not be read or written
        InvalidAsset = 8,      // an .lfld image is truncated, corrupt or of another format
        InvalidInput = 9,
        Cancelled = 10,
        Callback = 11,
        OutOfMemory = 12,
        Internal = 13,         // a bug: please report the message
    }

    /// <summary>lf_codec: how the asset stores its frames.</summary>
    public enum Codec : int { Raw = 0, Half = 1, Quant8 = 2, Quant16 = 3, Zfp3d = 4, Zfp4d = 5, Pred = 6 }

    /// <summary>lf_border: what sampling returns outside the domain.</summary>
    public enum Border : int
    {
        Clamp = 0,  // the value at the nearest voxel-centre point
        Zero = 1,   // zero
    }

    /// <summary>lf_buffer_mode: how Field.FromMemory treats the caller's memory.</summary>
    public enum BufferMode : int
    {
        Copy = 0,    // copied during the call
        Borrow = 1,  // read in place: 8-byte aligned, unchanged and alive until the field's last release
    }

    /// <summary>The field's voxel grid. Voxel (i, j, k) has its centre at
    /// Origin + (i + 1/2, j + 1/2, k + 1/2) * VoxelSize; frames are 3 floats per voxel, x fastest.</summary>
    public readonly struct Grid : IEquatable<Grid>
    {
        public readonly int Nx, Ny, Nz;
        public readonly double OriginX, OriginY, OriginZ;
        public readonly double VoxelSize;

        public Grid(int nx, int ny, int nz, double originX, double originY, double originZ, double voxelSize)
        {
            Nx = nx; Ny = ny; Nz = nz;
            OriginX = originX; OriginY = originY; OriginZ = originZ;
            VoxelSize = voxelSize;
        }

        internal Grid(Native.LfGrid g) : this(g.DimX, g.DimY, g.DimZ, g.OriginX, g.OriginY, g.OriginZ, g.VoxelSize) { }

        public (double X, double Y, double Z) Origin => (OriginX, OriginY, OriginZ);
        public long VoxelCount => (long)Nx * Ny * Nz;

        /// <summary>Floats in one decoded frame: 3 per voxel.</summary>
        public long FloatsPerFrame => 3 * VoxelCount;

        /// <summary>Voxel index x + nx * (y + ny * z), as decoded frames are laid out.</summary>
        public long VoxelIndex(int i, int j, int k) => i + (long)Nx * (j + (long)Ny * k);

        /// <summary>The world position of voxel (i, j, k)'s centre.</summary>
        public (double X, double Y, double Z) VoxelCentre(int i, int j, int k) =>
            (OriginX + (i + 0.5) * VoxelSize, OriginY + (j + 0.5) * VoxelSize, OriginZ + (k + 0.5) * VoxelSize);

        public bool Equals(Grid o) => Nx == o.Nx && Ny == o.Ny && Nz == o.Nz && OriginX.Equals(o.OriginX) &&
                                      OriginY.Equals(o.OriginY) && OriginZ.Equals(o.OriginZ) && VoxelSize.Equals(o.VoxelSize);
        public override bool Equals(object o) => o is Grid g && Equals(g);
        public override int GetHashCode() => ((Nx * 31 + Ny) * 31 + Nz) * 31 + VoxelSize.GetHashCode();
        public static bool operator ==(Grid a, Grid b) => a.Equals(b);
        public static bool operator !=(Grid a, Grid b) => !a.Equals(b);
        public override string ToString() =>
            $"{Nx}x{Ny}x{Nz} voxels of {VoxelSize} from ({OriginX}, {OriginY}, {OriginZ})";
    }

    /// <summary>What lf_field_get_info reports about a field; read once when the field opens.</summary>
    public sealed class FieldMetadata
    {
        /// <summary>K, the loop period in frames.</summary>
        public int FrameCount { get; }
        /// <summary>Frames per second: t (frames) = seconds * Fps.</summary>
        public double Fps { get; }
        public Grid Grid { get; }
        /// <summary>The domain box, world units.</summary>
        public (double X, double Y, double Z) BoundsMin { get; }
        public (double X, double Y, double Z) BoundsMax { get; }
        public Codec Codec { get; }
        /// <summary>The requested error bound, relative to MaxSpeed (0 for raw and half).</summary>
        public double Tolerance { get; }
        /// <summary>The largest |v| of the loop.</summary>
        public double MaxSpeed { get; }
        /// <summary>The largest |decoded - original| / MaxSpeed reached by the encoder.</summary>
        public double MaxRelError { get; }
        /// <summary>The compressed asset's size.</summary>
        public ulong AssetBytes { get; }
        /// <summary>K * voxels * 3 * 4: the loop uncompressed.</summary>
        public ulong DenseBytes { get; }
        /// <summary>The border the field samples with.</summary>
        public Border Border { get; }

        internal FieldMetadata(in Native.LfFieldInfo i)
        {
            FrameCount = i.FrameCount;
            Fps = i.Fps;
            Grid = new Grid(i.Grid);
            BoundsMin = (i.BoundsMinX, i.BoundsMinY, i.BoundsMinZ);
            BoundsMax = (i.BoundsMaxX, i.BoundsMaxY, i.BoundsMaxZ);
            Codec = (Codec)i.Codec;
            Tolerance = i.Tolerance;
            MaxSpeed = i.MaxSpeed;
            MaxRelError = i.MaxRelError;
            AssetBytes = i.AssetBytes;
            DenseBytes = i.DenseBytes;
            Border = (Border)i.Border;
        }

        /// <summary>The largest error reached, velocity units (MaxRelError * MaxSpeed).</summary>
        public double MaxError => MaxRelError * MaxSpeed;

        /// <summary>The loop's length in seconds.</summary>
        public double Duration => FrameCount / Fps;

        public override string ToString() =>
            $"K = {FrameCount} at {Fps} fps, {Grid}, {Codec}, max speed {MaxSpeed}, max rel. error {MaxRelError}, " +
            $"{AssetBytes} bytes ({DenseBytes} dense)";
    }

    /// <summary>How a field or sampler samples. Unset properties keep the library's defaults
    /// (lf_field_options_default); a null FieldOptions means all defaults.</summary>
    public sealed class FieldOptions
    {
        /// <summary>Outside the domain: clamp (the default) or zero.</summary>
        public Border? Border { get; set; }
        /// <summary>The decoded-unit cache per sampling thread, bytes (default 64 MiB).</summary>
        public ulong? CacheBytes { get; set; }
        /// <summary>Opening: true checks and decodes every unit at open, which then throws
        /// LoopfieldInvalidAssetException naming a corrupt unit (for loading at level start); false (the
        /// default) checks each unit at its first decode. Ignored by CreateSampler.</summary>
        public bool? VerifyAtOpen { get; set; }
        /// <summary>Field.Open: true memory-maps the file (less memory; on Linux and macOS a file
        /// truncated while open ends the process); false (the default) reads it into memory.</summary>
        public bool? MemoryMap { get; set; }
        /// <summary>Threads DecodeFrame and DecodeFrameHalf use: 1 (the default) the calling thread
        /// only, 0 all cores, n that many. Ignored by CreateSampler.</summary>
        public int? DecodeThreads { get; set; }

        /// <summary>The C struct: the library's defaults with the set properties applied.</summary>
        public unsafe Native.LfFieldOptions ToNative()
        {
            var o = new Native.LfFieldOptions { Size = (uint)sizeof(Native.LfFieldOptions) };
            Native.Check(Native.lf_field_options_default(&o));
            if (Border.HasValue) o.Border = (int)Border.Value;
            if (CacheBytes.HasValue) o.CacheBytes = CacheBytes.Value;
            if (VerifyAtOpen.HasValue) o.Verify = VerifyAtOpen.Value ? 1 : 0;
            if (MemoryMap.HasValue) o.Map = MemoryMap.Value ? 1 : 0;
            if (DecodeThreads.HasValue) o.DecodeThreads = DecodeThreads.Value;
            return o;
        }

        /// <summary>The library's defaults.</summary>
        public static FieldOptions Defaults()
        {
            var o = new FieldOptions().ToNative();
            return new FieldOptions
            {
                Border = (Border)o.Border, CacheBytes = o.CacheBytes, VerifyAtOpen = o.Verify != 0, MemoryMap = o.Map != 0,
                DecodeThreads = o.DecodeThreads
            };
        }
    }
}
