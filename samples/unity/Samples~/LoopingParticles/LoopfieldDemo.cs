// loopfield sample — builds a particle system in a looping field at play time and frames it.
using Loopfield;
using UnityEngine;

/// <summary>
/// Put this on an empty GameObject, give it a baked asset (an .lfld file renamed .lfld.bytes) and
/// press Play: it adds a child ParticleSystem emitting from the bottom of the field's box, a
/// LoopfieldParticles driver on it, and points the main camera at the box. See README.md.
/// </summary>
public sealed class LoopfieldDemo : MonoBehaviour
{
    [Tooltip("The baked asset, e.g. loopfield-demo/staggered.lfld renamed staggered.lfld.bytes")]
    public TextAsset asset;

    [Tooltip("Particles alive at once")]
    public int particleCount = 20000;

    [Tooltip("Seconds each particle lives")]
    public float lifetime = 6f;

    [Tooltip("Multiplies the field's velocity")]
    public float strength = 1f;

    [Tooltip("loopfield's z axis is up (a plume rises along z): turn it onto Unity's y")]
    public bool zUp = true;

    [Tooltip("Optional; otherwise an unlit particle material is made")]
    public Material particleMaterial;

    void Start()
    {
        if (asset == null)
        {
            Debug.LogError("LoopfieldDemo: no asset. Import an .lfld file renamed to .lfld.bytes and assign it.", this);
            return;
        }
        Bounds box;
        using (Field field = LoopfieldUnity.OpenField(asset))
        {
            box = field.GetBounds();
            Debug.Log($"LoopfieldDemo: {field.Info}", this);
        }

        var holder = new GameObject("Loopfield particles");
        holder.SetActive(false);  // configure everything before LoopfieldParticles.OnEnable opens the field
        holder.transform.SetParent(transform, false);
        if (zUp) holder.transform.localRotation = Quaternion.Euler(-90f, 0f, 0f);  // field z -> Unity y

        var system = holder.AddComponent<ParticleSystem>();
        system.Stop(true, ParticleSystemStopBehavior.StopEmittingAndClear);
        var main = system.main;
        main.maxParticles = particleCount;
        main.startLifetime = lifetime;
        main.startSpeed = 0f;  // the field moves them
        main.startSize = 0.01f * box.size.magnitude;
        main.simulationSpace = ParticleSystemSimulationSpace.Local;
        var emission = system.emission;
        emission.rateOverTime = particleCount / lifetime;
        var shape = system.shape;
        shape.shapeType = ParticleSystemShapeType.Box;  // the bottom tenth of the box (along z)
        shape.position = new Vector3(box.center.x, box.center.y, box.min.z + 0.05f * box.size.z);
        shape.scale = new Vector3(box.size.x, box.size.y, 0.1f * box.size.z);

        var renderer = holder.GetComponent<ParticleSystemRenderer>();
        renderer.sharedMaterial = particleMaterial != null ? particleMaterial : MakeMaterial();

        var driver = holder.AddComponent<LoopfieldParticles>();
        driver.asset = asset;
        driver.strength = strength;
        holder.SetActive(true);
        system.Play();

        Camera camera = Camera.main;
        if (camera != null)
        {
            Vector3 centre = holder.transform.TransformPoint(box.center);
            float distance = 1.6f * box.size.magnitude;
            camera.transform.position = centre + new Vector3(0f, 0.2f, -1f).normalized * distance;
            camera.transform.LookAt(centre);
            camera.nearClipPlane = 0.01f * distance;
            camera.farClipPlane = 10f * distance;
        }
    }

    static Material MakeMaterial()
    {
        // Built-in render pipeline, then URP, then HDRP's names; shaders a build may strip (the editor has them).
        foreach (string name in new[] { "Particles/Standard Unlit", "Universal Render Pipeline/Particles/Unlit",
                                        "HDRP/Unlit", "Sprites/Default" })
        {
            Shader shader = Shader.Find(name);
            if (shader != null) return new Material(shader) { color = new Color(1f, 0.75f, 0.45f, 1f) };
        }
        Debug.LogWarning("LoopfieldDemo: no particle shader found; assign Particle Material");
        return null;
    }
}
