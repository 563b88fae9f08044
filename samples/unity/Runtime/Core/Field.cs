// loopfield for .NET — a baked field: open an .lfld asset, sample it, decode its frames.
using System;
using System.Runtime.InteropServices;

namespace Loopfield
{
    /// <summary>
    /// A baked, looping velocity field (lf_field). Immutable: every method may be called from any
    /// number of threads at once (the library gives each thread its own decode cache; a Sampler
    /// per thread avoids even that lookup). Time is in frames (seconds * Fps), taken modulo
    /// FrameCount. Dispose releases it; the native field lives on while Samplers made from it, or
    /// Fields from Share(), still use it.
    /// </summary>
    public sealed unsafe class Field : VelocitySource, IDisposable
    {
        readonly FieldHandle handle;
        readonly FieldMetadata info;
        string provenance;

        Field(FieldHandle handle)
        {
            this.handle = handle;
            try
            {
                var raw = new Native.LfFieldInfo { Size = (uint)sizeof(Native.LfFieldInfo) };
                Native.Check(Native.lf_field_get_info(handle, &raw));
                info = new FieldMetadata(raw);
            }
            catch
            {
                handle.Dispose();
                throw;
            }
        }

        Field(FieldHandle handle, FieldMetadata info)
        {
            this.handle = handle;
            this.info = info;
        }

        // ------------------------------------------------------------ opening

        /// <summary>Opens an .lfld file (read into memory unless FieldOptions.MemoryMap; headers, tables and the
        /// provenance are checked at open, each unit's checksum at its first decode or at open with FieldOptions.VerifyAtOpen).
        /// A file that cannot be read throws LoopfieldIOException, one that is no valid asset
        /// LoopfieldInvalidAssetException. options: null for the defaults.</summary>
        public static Field Open(string path, FieldOptions options = null)
        {
            byte[] utf8 = Utf8.Encode(path, nameof(path));
            if (path.Length == 0) throw new ArgumentException("is empty", nameof(path));
            FieldHandle h;
            ResultCode r;
            fixed (byte* p = utf8)
            {
                if (options == null)
                    r = Native.lf_field_open(Native.HeaderVersion, p, null, out h);
                else
                {
                    Native.LfFieldOptions o = options.ToNative();
                    r = Native.lf_field_open(Native.HeaderVersion, p, &o, out h);
                }
            }
            return FromNative(r, h);
        }

        /// <summary>From an asset's bytes (e.g. a Unity TextAsset's); the bytes are copied. An empty
        /// array throws ArgumentException.</summary>
        public static Field FromBytes(byte[] bytes, FieldOptions options = null)
        {
            if (bytes == null) throw new ArgumentNullException(nameof(bytes));
            return FromBytes(new ReadOnlySpan<byte>(bytes), options);
        }

        /// <summary>From an asset's bytes; they are copied. Empty throws ArgumentException.</summary>
        public static Field FromBytes(ReadOnlySpan<byte> bytes, FieldOptions options = null)
        {
            if (bytes.Length == 0)
                throw new ArgumentException("holds no bytes: an .lfld asset is never empty", nameof(bytes));
            fixed (byte* p = &MemoryMarshal.GetReference(bytes))
                return FromMemory(p, bytes.Length, BufferMode.Copy, options);
        }

        /// <summary>From an asset image in unmanaged memory. With BufferMode.Borrow the memory is read in
        /// place: it must be 8-byte aligned and stay valid and unchanged until the field's last
        /// release (this Field's and every Sampler's and Share()'s).</summary>
        public static Field FromMemory(void* data, long bytes, BufferMode mode, FieldOptions options = null)
        {
            if (data == null) throw new ArgumentNullException(nameof(data));
            if (bytes <= 0)
                throw new ArgumentException("holds no bytes: an .lfld asset is never empty", nameof(bytes));
            FieldHandle h;
            ResultCode r;
            if (options == null)
                r = Native.lf_field_open_memory(Native.HeaderVersion, data, (ulong)bytes, (int)mode, null, out h);
            else
            {
                Native.LfFieldOptions o = options.ToNative();
                r = Native.lf_field_open_memory(Native.HeaderVersion, data, (ulong)bytes, (int)mode, &o, out h);
            }
            return FromNative(r, h);
        }

        static Field FromNative(ResultCode r, FieldHandle h)
        {
            if (r != ResultCode.Ok)
            {
                Exception e = LoopfieldException.FromResult(r, Utf8.Decode(Native.lf_last_error()));
                h?.Dispose();
                throw e;
            }
            return new Field(h);
        }

        // ------------------------------------------------------------ what it is

        public override FieldMetadata Info => info;
        /// <summary>K, the loop period in frames.</summary>
        public int FrameCount => info.FrameCount;
        public double Fps => info.Fps;
        public Grid Grid => info.Grid;
        public Border Border => info.Border;

        /// <summary>The handle, for calls through Native; valid until Dispose.</summary>
        public FieldHandle Handle => handle;

        public bool IsDisposed => handle.IsClosed;

        /// <summary>The bake's provenance, JSON.</summary>
        public string Provenance
        {
            get
            {
                ThrowIfDisposed();
                if (provenance == null)
                {
                    Native.Check(Native.lf_field_get_provenance(handle, out IntPtr json));
                    provenance = Utf8.Decode(json);
                }
                return provenance;
            }
        }

        /// <summary>A copy of the asset image (e.g. to store in an engine's own package).</summary>
        public byte[] GetAssetBytes()
        {
            ThrowIfDisposed();
            Native.Check(Native.lf_field_get_asset(handle, out IntPtr data, out ulong bytes));
            if (bytes > int.MaxValue) throw new NotSupportedException($"the asset holds {bytes} bytes, too many for an array");
            var copy = new byte[(int)bytes];
            if (bytes > 0) Marshal.Copy(data, copy, 0, (int)bytes);
            return copy;
        }

        /// <summary>Writes the asset to path, through a temporary file renamed when complete.</summary>
        public void Save(string path)
        {
            byte[] utf8 = Utf8.Encode(path, nameof(path));
            ThrowIfDisposed();
            fixed (byte* p = utf8)
                Native.Check(Native.lf_field_save(handle, p));
        }

        // ------------------------------------------------------------ frames

        /// <summary>Decodes frame k in [0, FrameCount) into output (3 floats per voxel, x fastest, e.g.
        /// an RGB32F 3D texture). An output shorter than Grid.FloatsPerFrame throws a LoopfieldException
        /// with Code BufferTooSmall, a k outside [0, K) one with Code OutOfRange. To play frames in
        /// order, a FramePlayer (CreatePlayer) decodes each for less.</summary>
        public void DecodeFrame(int k, float[] output) => FrameOutput.Decode(k, output, Floats);
        public void DecodeFrame(int k, Span<float> output) => FrameOutput.Decode(k, output, Floats);
        /// <summary>Unchecked memory of `floatCount` floats (the library checks the count).</summary>
        public void DecodeFrame(int k, float* output, long floatCount) => FrameOutput.Decode(k, output, floatCount, Floats);
        /// <summary>Frame k in a new array of Grid.FloatsPerFrame floats.</summary>
        public float[] DecodeFrame(int k) => FrameOutput.Decode(k, info, Floats);

        /// <summary>As DecodeFrame, as IEEE float16 bits (an RGB16F 3D texture).</summary>
        public void DecodeFrameHalf(int k, ushort[] output) => FrameOutput.Decode(k, output, Halves);
        public void DecodeFrameHalf(int k, Span<ushort> output) => FrameOutput.Decode(k, output, Halves);
        /// <summary>Unchecked memory of `halfCount` halves (the library checks the count).</summary>
        public void DecodeFrameHalf(int k, ushort* output, long halfCount) => FrameOutput.Decode(k, output, halfCount, Halves);
        public ushort[] DecodeFrameHalf(int k) => FrameOutput.Decode(k, info, Halves);

        ResultCode Floats(int k, float* output, ulong count)
        {
            ThrowIfDisposed();
            return Native.lf_field_decode_frame(handle, k, output, count);
        }

        ResultCode Halves(int k, ushort* output, ulong count)
        {
            ThrowIfDisposed();
            return Native.lf_field_decode_frame_half(handle, k, output, count);
        }

        /// <summary>A player of this field's frames for one consumer that plays them in order (see
        /// FramePlayer), decoding on the threads the field was opened with.</summary>
        public FramePlayer CreatePlayer()
        {
            ThrowIfDisposed();
            PlayerHandle h;
            ResultCode r = Native.lf_player_create(handle, out h);
            if (r != ResultCode.Ok)
            {
                Exception e = LoopfieldException.FromResult(r, Utf8.Decode(Native.lf_last_error()));
                h?.Dispose();
                throw e;
            }
            return new FramePlayer(h, info);
        }

        // ------------------------------------------------------------ sharing

        /// <summary>A sampler for one thread (see Sampler). options: null for the field's own.</summary>
        public Sampler CreateSampler(FieldOptions options = null)
        {
            ThrowIfDisposed();
            SamplerHandle h;
            ResultCode r;
            if (options == null)
                r = Native.lf_sampler_create(handle, null, out h);
            else
            {
                Native.LfFieldOptions o = options.ToNative();
                r = Native.lf_sampler_create(handle, &o, out h);
            }
            if (r != ResultCode.Ok)
            {
                Exception e = LoopfieldException.FromResult(r, Utf8.Decode(Native.lf_last_error()));
                h?.Dispose();
                throw e;
            }
            return new Sampler(h, info);
        }

        /// <summary>Another Field on the same native field (lf_field_retain): each is disposed on its own
        /// and the field lives until the last is.</summary>
        public Field Share()
        {
            ThrowIfDisposed();
            bool added = false;
            handle.DangerousAddRef(ref added);
            try
            {
                IntPtr raw = handle.DangerousGetHandle();
                Native.Check(Native.lf_field_retain(handle));
                return new Field(new FieldHandle(raw), info);
            }
            finally
            {
                if (added) handle.DangerousRelease();
            }
        }

        public void Dispose() => handle.Dispose();

        internal override void ThrowIfDisposed()
        {
            if (handle.IsClosed) throw new ObjectDisposedException(nameof(Field), "the field has been disposed");
        }

        internal override ResultCode SampleNative(double t, float* xyz, float* velocity) =>
            Native.lf_sample(handle, t, xyz, velocity);

        internal override ResultCode SampleBatchNative(double t, float* xyz, ulong count, float* velocities) =>
            Native.lf_sample_batch(handle, t, xyz, count, velocities);

        public override string ToString() => IsDisposed ? "Field (disposed)" : "Field: " + info;
    }
}
