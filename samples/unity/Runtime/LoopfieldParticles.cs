// loopfield for Unity — drives a ParticleSystem with a looping velocity field.
using Unity.Collections;
using UnityEngine;

namespace Loopfield
{
    /// <summary>
    /// Each frame: reads the particles, samples the field once for all of them (one batch
    /// call), and sets their velocities. The field's world space is this object's local
    /// space, so moving or scaling the object moves the field.
    /// </summary>
    [RequireComponent(typeof(ParticleSystem))]
    public sealed class LoopfieldParticles : MonoBehaviour
    {
        [Tooltip("Baked .lfld asset, relative to StreamingAssets")]
        public string assetPath = "plume.lfld";
        [Tooltip("Multiplies the sampled velocity")]
        public float strength = 1f;
        public LfBorder border = LfBorder.Clamp;

        ParticleSystem system;
        LoopfieldField field;
        ParticleSystem.Particle[] particles;
        NativeArray<Vector3> points, velocities;

        void OnEnable()
        {
            system = GetComponent<ParticleSystem>();
            field = LoopfieldField.Open(System.IO.Path.Combine(Application.streamingAssetsPath, assetPath), border);
            var main = system.main;
            main.simulationSpace = ParticleSystemSimulationSpace.Local;
            Allocate(main.maxParticles);
        }

        void Allocate(int capacity)
        {
            if (points.IsCreated) { points.Dispose(); velocities.Dispose(); }
            particles = new ParticleSystem.Particle[capacity];
            points = new NativeArray<Vector3>(capacity, Allocator.Persistent);
            velocities = new NativeArray<Vector3>(capacity, Allocator.Persistent);
        }

        void LateUpdate()
        {
            if (system.main.maxParticles != particles.Length) Allocate(system.main.maxParticles);
            int count = system.GetParticles(particles);
            for (int i = 0; i < count; ++i) points[i] = particles[i].position;
            double frameTime = Time.timeAsDouble * field.Fps;  // any t: the field loops by itself
            field.SampleBatch(frameTime, points.GetSubArray(0, count), velocities.GetSubArray(0, count));
            for (int i = 0; i < count; ++i) particles[i].velocity = velocities[i] * strength;
            system.SetParticles(particles, count);
        }

        void OnDisable()
        {
            field?.Dispose();
            field = null;
            if (points.IsCreated) { points.Dispose(); velocities.Dispose(); }
        }
    }
}
