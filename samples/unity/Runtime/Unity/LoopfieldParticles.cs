// loopfield for Unity — drives a ParticleSystem with a looping velocity field.
using System.IO;
using Unity.Collections;
using UnityEngine;

namespace Loopfield
{
    /// <summary>
    /// Each LateUpdate: reads the live particles, samples the field once for all of them (one batch
    /// call through this component's own Sampler) and sets their velocities. The field's world
    /// space is this object's local space (the system simulates in local space), so moving, turning
    /// or scaling the object moves the field. Time is the game's running time in frames, which loops
    /// by itself.
    /// </summary>
    [RequireComponent(typeof(ParticleSystem))]
    [DisallowMultipleComponent]
    [AddComponentMenu("Effects/Loopfield Particles")]
    public sealed class LoopfieldParticles : MonoBehaviour
    {
        [Tooltip("The baked .lfld asset, renamed to .bytes (a TextAsset): works on every platform")]
        public TextAsset asset;

        [Tooltip("Used when Asset is empty: a path relative to StreamingAssets (not on Android or WebGL)")]
        public string streamingAssetPath = "plume.lfld";

        [Tooltip("Outside the field's box: the nearest boundary value (Clamp) or zero")]
        public Border border = Border.Clamp;

        [Tooltip("Multiplies the sampled velocity")]
        public float strength = 1f;

        [Tooltip("Multiplies the game's time: 0.5 plays the loop at half speed")]
        public float timeScale = 1f;

        [Tooltip("Added to the time, in frames: offsets this system in the loop")]
        public float phase;

        ParticleSystem system;
        Field field;
        Sampler sampler;
        ParticleSystem.Particle[] particles;
        NativeArray<Vector3> points, velocities;

        /// <summary>The open field while enabled, else null.</summary>
        public Field Field => field;

        void OnEnable()
        {
            system = GetComponent<ParticleSystem>();
            var options = new FieldOptions { Border = border };
            try
            {
                field = asset != null
                    ? LoopfieldUnity.OpenField(asset, options)
                    : Field.Open(Path.Combine(Application.streamingAssetsPath, streamingAssetPath), options);
                sampler = field.CreateSampler();  // LateUpdate runs on the main thread only
            }
            catch (System.Exception e)  // a missing or invalid asset, or no native library (DllNotFoundException)
            {
                Debug.LogException(e, this);
                field?.Dispose();
                field = null;
                enabled = false;
                return;
            }
            var main = system.main;
            main.simulationSpace = ParticleSystemSimulationSpace.Local;
            Allocate(main.maxParticles);
        }

        void Allocate(int capacity)
        {
            Free();
            particles = new ParticleSystem.Particle[capacity];
            points = new NativeArray<Vector3>(capacity, Allocator.Persistent);
            velocities = new NativeArray<Vector3>(capacity, Allocator.Persistent);
        }

        void Free()
        {
            if (points.IsCreated) points.Dispose();
            if (velocities.IsCreated) velocities.Dispose();
        }

        void LateUpdate()
        {
            if (sampler == null) return;
            int capacity = system.main.maxParticles;
            if (capacity != particles.Length) Allocate(capacity);
            int count = system.GetParticles(particles);
            if (count == 0) return;
            for (int i = 0; i < count; ++i) points[i] = particles[i].position;
            double t = Time.timeAsDouble * timeScale * field.Fps + phase;
            sampler.SampleBatch(t, points.GetSubArray(0, count), velocities.GetSubArray(0, count));
            for (int i = 0; i < count; ++i) particles[i].velocity = velocities[i] * strength;
            system.SetParticles(particles, count);
        }

        void OnDisable()
        {
            sampler?.Dispose();
            sampler = null;
            field?.Dispose();
            field = null;
            Free();
        }

        void OnDrawGizmosSelected()
        {
            if (field == null) return;
            Bounds box = field.GetBounds();
            Gizmos.matrix = transform.localToWorldMatrix;
            Gizmos.color = new Color(0.3f, 0.8f, 1f, 0.8f);
            Gizmos.DrawWireCube(box.center, box.size);
        }
    }
}
