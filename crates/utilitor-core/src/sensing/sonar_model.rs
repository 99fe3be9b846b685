//! Ultrasonic transducers whose data sheets supply a sonar's defaults (`model: KEY`); keys given
//! with the sonar override them.

/// A registered transducer model.
#[derive(Debug, Clone, Copy)]
pub struct SonarModel {
    /// The key in robot files.
    pub key: &'static str,
    /// What it is and where its numbers come from.
    pub summary: &'static str,
    /// The defaults, as sonar keys (YAML).
    pub defaults: &'static str,
    /// The shortest time between two pings of one transducer, s.
    pub min_ping_interval: f64,
}

/// Every registered model.
pub const SONAR_MODELS: [SonarModel; 2] = [
    SonarModel {
        key: "polaroid-6500",
        summary: "Polaroid 6500 ranging module with the 600-series electrostatic transducer (Pioneer, B21r): \
                  beam ≈ 30°, 0.15–10.7 m (data sheet); 25 pings/s as the Pioneer firmware fires them; \
                  5 rays, specular loss beyond 15° and noise 1 cm + 1 % are REPRESENTATIVE",
        defaults: "{field_of_view: 0.5236, min_range: 0.15, max_range: 10.7, rays: 5, critical_angle: 0.2618, \
                   update_rate: 25.0, noise: {std: 0.01, std_per_m: 0.01}}",
        min_ping_interval: 0.0,
    },
    SonarModel {
        key: "hc-sr04",
        summary: "HC-SR04 hobby module: beam ≈ 15°, 0.02–4 m, at least 60 ms between pings, 3 mm resolution \
                  (data sheet); 3 rays and specular loss beyond 15° are REPRESENTATIVE",
        defaults: "{field_of_view: 0.2618, min_range: 0.02, max_range: 4.0, rays: 3, critical_angle: 0.2618, \
                   update_rate: 16.0, noise: {std: 0.003, std_per_m: 0.005}}",
        min_ping_interval: 0.06,
    },
];

/// The model called `key`.
pub fn find(key: &str) -> Option<&'static SonarModel> {
    SONAR_MODELS.iter().find(|m| m.key == key)
}
