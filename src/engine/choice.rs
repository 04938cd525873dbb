//! Which backend an engine runs on: the user's choice, and the policy
//! that resolves `auto` (a hardware GPU, else the fast CPU path; never a
//! software adapter unless asked for).

/// Which backend to run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BackendChoice {
    /// A hardware GPU if one opens, else the fast CPU path. A software
    /// adapter (device type `Cpu`, such as lavapipe) is never taken by
    /// `Auto`: it is slower than the fast path (`choose`).
    Auto,
    /// The scalar CPU reference (the oracle).
    Reference,
    /// The fast CPU path: fused passes where a plan has one, else the reference.
    Fast,
    /// A GPU adapter: the best one (a software one when there is no
    /// other), or the one named (see `GpuContext::open`).
    Gpu(Option<String>),
    /// The `index`th compute adapter of `gpu::list_adapters`.
    GpuNumber(usize),
}

/// What an `Auto` choice resolves to, given the compute adapters offered
/// (best first, `gpu::adapter_kinds`): the first hardware adapter, else
/// the fast CPU path; with the one-line reason printed to the user.
/// Every other choice resolves to itself.
pub fn choose(
    choice: &BackendChoice,
    adapters: &[(String, wgpu::DeviceType)],
) -> (BackendChoice, String) {
    if *choice != BackendChoice::Auto {
        return (choice.clone(), "as asked".into());
    }
    if let Some(k) = adapters
        .iter()
        .position(|(_, t)| *t != wgpu::DeviceType::Cpu)
    {
        return (
            BackendChoice::GpuNumber(k),
            format!("auto: the hardware adapter {}", adapters[k].0),
        );
    }
    let software: Vec<&str> = adapters.iter().map(|(n, _)| n.as_str()).collect();
    let why = if software.is_empty() {
        "auto: no GPU adapter".to_string()
    } else {
        format!(
            "auto: no hardware GPU; the software adapter {} is slower, ask for it with --backend gpu",
            software.join(", ")
        )
    };
    (BackendChoice::Fast, why)
}

#[cfg(test)]
mod tests {
    use super::{choose, BackendChoice};
    use wgpu::DeviceType;

    fn offered(list: &[(&str, DeviceType)]) -> Vec<(String, DeviceType)> {
        list.iter().map(|(n, t)| (n.to_string(), *t)).collect()
    }

    #[test]
    fn auto_takes_the_first_hardware_adapter() {
        let a = offered(&[
            ("llvmpipe", DeviceType::Cpu),
            ("RTX", DeviceType::DiscreteGpu),
        ]);
        let (c, why) = choose(&BackendChoice::Auto, &a);
        assert_eq!(c, BackendChoice::GpuNumber(1));
        assert!(why.contains("RTX"), "{why}");
    }

    #[test]
    fn auto_never_takes_a_software_adapter() {
        let a = offered(&[("llvmpipe (LLVM 15.0.6, 256 bits)", DeviceType::Cpu)]);
        let (c, why) = choose(&BackendChoice::Auto, &a);
        assert_eq!(c, BackendChoice::Fast);
        assert!(
            why.contains("llvmpipe") && why.contains("--backend gpu"),
            "{why}"
        );
        let (c, why) = choose(&BackendChoice::Auto, &[]);
        assert_eq!(c, BackendChoice::Fast);
        assert!(why.contains("no GPU"), "{why}");
    }

    #[test]
    fn other_choices_are_kept() {
        let a = offered(&[("llvmpipe", DeviceType::Cpu)]);
        for c in [
            BackendChoice::Fast,
            BackendChoice::Reference,
            BackendChoice::Gpu(None),
            BackendChoice::Gpu(Some("llvm".into())),
            BackendChoice::GpuNumber(0),
        ] {
            assert_eq!(choose(&c, &a).0, c);
        }
    }
}
