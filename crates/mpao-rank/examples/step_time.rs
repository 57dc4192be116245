//! Times one training step and one single-image forward pass of each architecture.
use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Device, Tensor};
use mpao_rank::model::{bce_with_logits, RankNetConfig};
use std::time::Instant;

fn main() {
    let names: Vec<String> = std::env::args().skip(1).collect();
    for name in &names {
        let mut parts = name.split(':');
        let arch = parts.next().unwrap();
        let batch: usize = parts.next().map_or(32, |b| b.parse().unwrap());
        let mut config = RankNetConfig::by_name(arch).unwrap();
        if let Some(w) = parts.next() {
            let w: usize = w.parse().unwrap();
            config.input_width = w;
            config.input_height = w * 3 / 4;
        }
        let device = Device::flex().autodiff();
        let mut model = config.init(&device);
        let mut optim = AdamConfig::new().init();
        let (h, w) = (config.input_height, config.input_width);
        let mut times = vec![];
        for _ in 0..4 {
            let x = Tensor::<4>::ones([batch, 3, h, w], &device);
            let y = Tensor::<2>::zeros([batch, 7040], &device);
            let t = Instant::now();
            let loss = bce_with_logits(model.forward(x), y);
            let grads = GradientsParams::from_grads(loss.backward(), &model);
            model = optim.step(1e-3, model, grads);
            let _ = model.fc2.weight.val().into_data();
            times.push(t.elapsed().as_secs_f64());
        }
        let valid = model.valid();
        let plain = Device::flex();
        let mut inf = vec![];
        for _ in 0..10 {
            let x = Tensor::<4>::ones([1, 3, h, w], &plain);
            let t = Instant::now();
            let _ = valid.forward(x).into_data();
            inf.push(t.elapsed().as_secs_f64());
        }
        inf.sort_by(f64::total_cmp);
        println!("{arch} batch {batch} {w}x{h}: step {:.3} s (steps {:?}), params {}, single forward median {:.2} ms", times[2..].iter().sum::<f64>()/2.0, times.iter().map(|t| (t*1000.0).round()).collect::<Vec<_>>(), valid.num_params(), inf[5]*1000.0);
    }
}
