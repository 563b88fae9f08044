// loopfield for .NET — a per-thread sampler (lf_sampler).
using System;
using System.Threading;

namespace Loopfield
{
    /// <summary>
    /// A sampler of one field for one thread at a time (lf_sampler_create): it owns its decode
    /// cache, so its calls skip the per-thread cache lookup that Field's do. NOT thread-safe:
    /// create one per thread (Field.CreateSampler); it may pass from one thread to another between
    /// calls, but two calls at once on one Sampler throw InvalidOperationException (a best-effort
    /// check, not a lock). It keeps its field alive: disposing the Field first is allowed.
    /// Results equal Field.Sample's with the same options.
    /// </summary>
    public sealed unsafe class Sampler : VelocitySource, IDisposable
    {
        readonly SamplerHandle handle;
        readonly FieldMetadata info;
        int busy;

        internal Sampler(SamplerHandle handle, FieldMetadata info)
        {
            this.handle = handle;
            this.info = info;
        }

        /// <summary>The field's info (its Border is the field's own, not this sampler's options').</summary>
        public override FieldMetadata Info => info;

        /// <summary>The handle, for calls through Native; valid until Dispose.</summary>
        public SamplerHandle Handle => handle;

        public bool IsDisposed => handle.IsClosed;

        public void Dispose() => handle.Dispose();

        internal override void ThrowIfDisposed()
        {
            if (handle.IsClosed) throw new ObjectDisposedException(nameof(Sampler), "the sampler has been disposed");
        }

        internal override void Enter()
        {
            ThrowIfDisposed();
            if (Interlocked.Exchange(ref busy, 1) != 0)
                throw new InvalidOperationException(
                    "a Sampler was used by two threads at once: it is not thread-safe, create one per thread");
        }

        internal override void Exit() => Volatile.Write(ref busy, 0);

        internal override ResultCode SampleNative(double t, float* xyz, float* velocity) =>
            Native.lf_sampler_sample(handle, t, xyz, velocity);

        internal override ResultCode SampleBatchNative(double t, float* xyz, ulong count, float* velocities) =>
            Native.lf_sampler_sample_batch(handle, t, xyz, count, velocities);

        public override string ToString() => IsDisposed ? "Sampler (disposed)" : "Sampler of a field: " + info;
    }
}
