# Identified discrete LTI model of Eq. 12 (one step = one wingbeat).
# Regenerate: scripts/identify.py campaign --experiments 128 --jobs 2 --out ros2_ws/src/mfi_control/config/identified_model.yaml --report-dir /tmp/modelq2/ident --run-dir /tmp/modelq2/identrun (provenance below)
format: mfi_lti_model
format_version: 1
wingbeat_period_s: 0.006666666666666667
state_names: [roll, pitch, yaw, w_x, w_y, w_z]
state_units: [rad, rad, rad, rad/s, rad/s, rad/s]
input_names: [gamma, alpha_l, alpha_r]
A:
- [1.0, 0.0, 0.0, 0.006666666666666667, 0.0, 0.0]
- [0.0, 1.0, 0.0, 0.0, 0.006666666666666667, 0.0]
- [0.0, 0.0, 1.0, 0.0, 0.0, 0.006666666666666667]
- [0.01501563581195024, -0.0041205812683681176, 0.016473612021103406, 0.9984789700922945, -0.0026543376441892593, -0.0028952924585487656]
- [-0.005353639121909981, 0.002605410401731234, -0.005899721721300895, 0.001149652711980655, 0.9997913419104768, 0.0013558943698027666]
- [-0.0037092300907054345, -0.00919656802562234, 0.020530551672655155, 0.001405161597481857, 0.0014022628393186608, 0.999826071220345]
B:
- [0.0, 0.0, 0.0]
- [0.0, 0.0, 0.0]
- [0.0, 0.0, 0.0]
- [-33.35093427548653, -8.040981842232274, 8.06714199568431]
- [-0.07321163989312705, -2.6038176671515565, -2.6730911247107656]
- [2.6916019624897842, 22.106942284683107, -22.12122364352777]
provenance:
  source: bags (graph campaign)
  command: scripts/identify.py campaign --experiments 128 --jobs 2 --out ros2_ws/src/mfi_control/config/identified_model.yaml --report-dir /tmp/modelq2/ident --run-dir /tmp/modelq2/identrun
  config:
    n_experiments: 128
    n_wingbeats: 20
    excitation:
      distribution: uniform
      amplitude: [0.03, 0.15, 0.02]
      hold_wingbeats: 3
      offset: [0.0, 0.0, 0.0]
      seed: 0
      basis: torque
      lead_in_wingbeats: 0
    initial: {angle_amplitude_rad: 0.1745, rate_amplitude_rad_s: 0.5}
    seed: 0
    frequency_hz: 150.0
    discard_wingbeats: 0
    max_angle_rad: 0.35
    min_segment_wingbeats: 5
  validation_config:
    n_experiments: 20
    n_wingbeats: 50
    excitation:
      distribution: uniform
      amplitude: [0.0045, 0.018, 0.0022]
      hold_wingbeats: 3
      offset: [0.0, 0.0, 0.0]
      seed: 0
      basis: torque
      lead_in_wingbeats: 1
    initial: {angle_amplitude_rad: 0.035, rate_amplitude_rad_s: 0.05}
    seed: 0
    frequency_hz: 150.0
    discard_wingbeats: 0
    max_angle_rad: .inf
    min_segment_wingbeats: 5
  seed: 0
  noiseless_sensors: false
  initial_rate_note: initial rates are wingbeat means; the plant starts on the hover orbit (mfi_sim.trim.hover_rate_offset)
  bags: [/tmp/modelq2/identrun/exp_0000/bag, /tmp/modelq2/identrun/exp_0001/bag, /tmp/modelq2/identrun/exp_0002/bag, /tmp/modelq2/identrun/exp_0003/bag, /tmp/modelq2/identrun/exp_0004/bag, /tmp/modelq2/identrun/exp_0005/bag,
    /tmp/modelq2/identrun/exp_0006/bag, /tmp/modelq2/identrun/exp_0007/bag, /tmp/modelq2/identrun/exp_0008/bag, /tmp/modelq2/identrun/exp_0009/bag, /tmp/modelq2/identrun/exp_0010/bag, /tmp/modelq2/identrun/exp_0011/bag,
    /tmp/modelq2/identrun/exp_0012/bag, /tmp/modelq2/identrun/exp_0013/bag, /tmp/modelq2/identrun/exp_0014/bag, /tmp/modelq2/identrun/exp_0015/bag, /tmp/modelq2/identrun/exp_0016/bag, /tmp/modelq2/identrun/exp_0017/bag,
    /tmp/modelq2/identrun/exp_0018/bag, /tmp/modelq2/identrun/exp_0019/bag, /tmp/modelq2/identrun/exp_0020/bag, /tmp/modelq2/identrun/exp_0021/bag, /tmp/modelq2/identrun/exp_0022/bag, /tmp/modelq2/identrun/exp_0023/bag,
    /tmp/modelq2/identrun/exp_0024/bag, /tmp/modelq2/identrun/exp_0025/bag, /tmp/modelq2/identrun/exp_0026/bag, /tmp/modelq2/identrun/exp_0027/bag, /tmp/modelq2/identrun/exp_0028/bag, /tmp/modelq2/identrun/exp_0029/bag,
    /tmp/modelq2/identrun/exp_0030/bag, /tmp/modelq2/identrun/exp_0031/bag, /tmp/modelq2/identrun/exp_0032/bag, /tmp/modelq2/identrun/exp_0033/bag, /tmp/modelq2/identrun/exp_0034/bag, /tmp/modelq2/identrun/exp_0035/bag,
    /tmp/modelq2/identrun/exp_0036/bag, /tmp/modelq2/identrun/exp_0037/bag, /tmp/modelq2/identrun/exp_0038/bag, /tmp/modelq2/identrun/exp_0039/bag, /tmp/modelq2/identrun/exp_0040/bag, /tmp/modelq2/identrun/exp_0041/bag,
    /tmp/modelq2/identrun/exp_0042/bag, /tmp/modelq2/identrun/exp_0043/bag, /tmp/modelq2/identrun/exp_0044/bag, /tmp/modelq2/identrun/exp_0045/bag, /tmp/modelq2/identrun/exp_0046/bag, /tmp/modelq2/identrun/exp_0047/bag,
    /tmp/modelq2/identrun/exp_0048/bag, /tmp/modelq2/identrun/exp_0049/bag, /tmp/modelq2/identrun/exp_0050/bag, /tmp/modelq2/identrun/exp_0051/bag, /tmp/modelq2/identrun/exp_0052/bag, /tmp/modelq2/identrun/exp_0053/bag,
    /tmp/modelq2/identrun/exp_0054/bag, /tmp/modelq2/identrun/exp_0055/bag, /tmp/modelq2/identrun/exp_0056/bag, /tmp/modelq2/identrun/exp_0057/bag, /tmp/modelq2/identrun/exp_0058/bag, /tmp/modelq2/identrun/exp_0059/bag,
    /tmp/modelq2/identrun/exp_0060/bag, /tmp/modelq2/identrun/exp_0061/bag, /tmp/modelq2/identrun/exp_0062/bag, /tmp/modelq2/identrun/exp_0063/bag, /tmp/modelq2/identrun/exp_0064/bag, /tmp/modelq2/identrun/exp_0065/bag,
    /tmp/modelq2/identrun/exp_0066/bag, /tmp/modelq2/identrun/exp_0067/bag, /tmp/modelq2/identrun/exp_0068/bag, /tmp/modelq2/identrun/exp_0069/bag, /tmp/modelq2/identrun/exp_0070/bag, /tmp/modelq2/identrun/exp_0071/bag,
    /tmp/modelq2/identrun/exp_0072/bag, /tmp/modelq2/identrun/exp_0073/bag, /tmp/modelq2/identrun/exp_0074/bag, /tmp/modelq2/identrun/exp_0075/bag, /tmp/modelq2/identrun/exp_0076/bag, /tmp/modelq2/identrun/exp_0077/bag,
    /tmp/modelq2/identrun/exp_0078/bag, /tmp/modelq2/identrun/exp_0079/bag, /tmp/modelq2/identrun/exp_0080/bag, /tmp/modelq2/identrun/exp_0081/bag, /tmp/modelq2/identrun/exp_0082/bag, /tmp/modelq2/identrun/exp_0083/bag,
    /tmp/modelq2/identrun/exp_0084/bag, /tmp/modelq2/identrun/exp_0085/bag, /tmp/modelq2/identrun/exp_0086/bag, /tmp/modelq2/identrun/exp_0087/bag, /tmp/modelq2/identrun/exp_0088/bag, /tmp/modelq2/identrun/exp_0089/bag,
    /tmp/modelq2/identrun/exp_0090/bag, /tmp/modelq2/identrun/exp_0091/bag, /tmp/modelq2/identrun/exp_0092/bag, /tmp/modelq2/identrun/exp_0093/bag, /tmp/modelq2/identrun/exp_0094/bag, /tmp/modelq2/identrun/exp_0095/bag,
    /tmp/modelq2/identrun/exp_0096/bag, /tmp/modelq2/identrun/exp_0097/bag, /tmp/modelq2/identrun/exp_0098/bag, /tmp/modelq2/identrun/exp_0099/bag, /tmp/modelq2/identrun/exp_0100/bag, /tmp/modelq2/identrun/exp_0101/bag,
    /tmp/modelq2/identrun/exp_0102/bag, /tmp/modelq2/identrun/exp_0103/bag, /tmp/modelq2/identrun/exp_0104/bag, /tmp/modelq2/identrun/exp_0105/bag, /tmp/modelq2/identrun/exp_0106/bag, /tmp/modelq2/identrun/exp_0107/bag,
    /tmp/modelq2/identrun/exp_0108/bag, /tmp/modelq2/identrun/exp_0109/bag, /tmp/modelq2/identrun/exp_0110/bag, /tmp/modelq2/identrun/exp_0111/bag, /tmp/modelq2/identrun/exp_0112/bag, /tmp/modelq2/identrun/exp_0113/bag,
    /tmp/modelq2/identrun/exp_0114/bag, /tmp/modelq2/identrun/exp_0115/bag, /tmp/modelq2/identrun/exp_0116/bag, /tmp/modelq2/identrun/exp_0117/bag, /tmp/modelq2/identrun/exp_0118/bag, /tmp/modelq2/identrun/exp_0119/bag,
    /tmp/modelq2/identrun/exp_0120/bag, /tmp/modelq2/identrun/exp_0121/bag, /tmp/modelq2/identrun/exp_0122/bag, /tmp/modelq2/identrun/exp_0123/bag, /tmp/modelq2/identrun/exp_0124/bag, /tmp/modelq2/identrun/exp_0125/bag,
    /tmp/modelq2/identrun/exp_0126/bag, /tmp/modelq2/identrun/exp_0127/bag]
  validation_bags: [/tmp/modelq2/identrun/validation/exp_0128/bag, /tmp/modelq2/identrun/validation/exp_0129/bag, /tmp/modelq2/identrun/validation/exp_0130/bag, /tmp/modelq2/identrun/validation/exp_0131/bag,
    /tmp/modelq2/identrun/validation/exp_0132/bag, /tmp/modelq2/identrun/validation/exp_0133/bag, /tmp/modelq2/identrun/validation/exp_0134/bag, /tmp/modelq2/identrun/validation/exp_0135/bag, /tmp/modelq2/identrun/validation/exp_0136/bag,
    /tmp/modelq2/identrun/validation/exp_0137/bag, /tmp/modelq2/identrun/validation/exp_0138/bag, /tmp/modelq2/identrun/validation/exp_0139/bag, /tmp/modelq2/identrun/validation/exp_0140/bag, /tmp/modelq2/identrun/validation/exp_0141/bag,
    /tmp/modelq2/identrun/validation/exp_0142/bag, /tmp/modelq2/identrun/validation/exp_0143/bag, /tmp/modelq2/identrun/validation/exp_0144/bag, /tmp/modelq2/identrun/validation/exp_0145/bag, /tmp/modelq2/identrun/validation/exp_0146/bag,
    /tmp/modelq2/identrun/validation/exp_0147/bag]
fit_statistics:
  period_s: 0.006666666666666667
  unconstrained:
    kind: unconstrained
    input_lag: true
    n_triples: 1831
    n_segments: 128
    condition_number: 17.93993730912113
    condition_number_raw: 351.2280328497969
    residual_rms: {roll: 0.013019688066055439, pitch: 0.01340647205724669, yaw: 0.023333489662341996, w_x: 0.058731739625490685, w_y: 0.05289307582073618, w_z: 0.0600954564038941}
    B_now:
    - [-0.07086890483352037, -0.04237468192875814, 0.04214947066131527]
    - [-0.006118520857510155, -0.022305339883439773, 0.009803757051046498]
    - [0.01541058205694373, 0.10605382351284053, -0.11190263449262683]
    - [-16.310707903257633, -3.613919866714117, 3.61667704821859]
    - [-0.19068328605307563, -1.4410147675478286, -1.64738658337126]
    - [11.974022116606402, 14.055634504449461, -14.015295716942653]
    B_prev:
    - [-0.04184730369716942, -0.0025292794636019343, 0.005887292582390367]
    - [0.00822382751088865, 0.021206656219384647, -0.025110217194169688]
    - [0.0043075413840606164, -0.031190678235407384, 0.03173402315429809]
    - [-17.04022637222888, -4.427061975518173, 4.450464947465722]
    - [0.11747164615994858, -1.1628028996037278, -1.0257045413395058]
    - [-9.282420154116608, 8.05130778023367, -8.105927926585137]
    structure_closeness: {a11_vs_identity: 0.014338526413693778, a12_vs_t_identity: 0.06263412661841994, a22_vs_identity: 0.002881927551399267, b_upper_vs_zero: 0.00363956194482929, b22_off_pattern: 0.2472248919355009}
    A:
    - [0.9928397085906334, -0.004355377545816124, 0.002772599517265562, 0.006499316352626178, -1.5482632820542432e-06, -0.00029545045163503216]
    - [0.004033864553354888, 0.9895055206469576, -0.0006414955663951016, 7.149938236986403e-05, 0.006665473120639715, -5.048570735729834e-05]
    - [-0.00022724795253248204, -0.0021074962974785335, 0.9798123115372753, 0.00012323184678880884, 7.165574809625815e-05, 0.0072829366191685535]
    - [0.015015635811960748, -0.004120581268368673, 0.016473612021100738, 0.998478970092294, -0.0026543376441894653, -0.0028952924585488103]
    - [-0.005353639121909981, 0.002605410401731234, -0.005899721721300895, 0.001149652711980655, 0.9997913419104768, 0.0013558943698027666]
    - [-0.0037092300907009407, -0.00919656802561683, 0.020530551672658198, 0.0014051615974817351, 0.001402262839318939, 0.9998260712203442]
    B:
    - [-0.1127162085306898, -0.044903961392360074, 0.048036763243705635]
    - [0.0021053066533784958, -0.0010986836640551265, -0.01530646014312319]
    - [0.019718123441004348, 0.07486314527743314, -0.08016861133832874]
    - [-33.35093427548651, -8.04098184223229, 8.067141995684313]
    - [-0.07321163989312705, -2.6038176671515565, -2.6730911247107656]
    - [2.691601962489795, 22.10694228468313, -22.12122364352779]
  structured:
    kind: structured
    input_lag: true
    n_triples: 1831
    n_segments: 128
    condition_number: 17.93993730912113
    condition_number_raw: 351.2280328497969
    residual_rms: {roll: 0.01326852849476142, pitch: 0.013558959087539423, yaw: 0.023575612660070275, w_x: 0.05873173962549067, w_y: 0.05289307582073618, w_z: 0.060095456403894104}
    B_now:
    - [0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0]
    - [-16.310707903257644, -3.613919866714106, 3.616677048218587]
    - [-0.19068328605307563, -1.4410147675478286, -1.64738658337126]
    - [11.974022116606394, 14.05563450444944, -14.015295716942635]
    B_prev:
    - [0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0]
    - [-17.040226372228886, -4.427061975518169, 4.450464947465722]
    - [0.11747164615994858, -1.1628028996037278, -1.0257045413395058]
    - [-9.28242015411661, 8.051307780233667, -8.105927926585137]
    structure_closeness: {a11_vs_identity: 0.0, a12_vs_t_identity: 0.0, a22_vs_identity: 0.00288192755139907, b_upper_vs_zero: 0.0, b22_off_pattern: 0.2472248919355006}
    A:
    - [1.0, 0.0, 0.0, 0.006666666666666667, 0.0, 0.0]
    - [0.0, 1.0, 0.0, 0.0, 0.006666666666666667, 0.0]
    - [0.0, 0.0, 1.0, 0.0, 0.0, 0.006666666666666667]
    - [0.01501563581195024, -0.0041205812683681176, 0.016473612021103406, 0.9984789700922945, -0.0026543376441892593, -0.0028952924585487656]
    - [-0.005353639121909981, 0.002605410401731234, -0.005899721721300895, 0.001149652711980655, 0.9997913419104768, 0.0013558943698027666]
    - [-0.0037092300907054345, -0.00919656802562234, 0.020530551672655155, 0.001405161597481857, 0.0014022628393186608, 0.999826071220345]
    B:
    - [0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0]
    - [-33.35093427548653, -8.040981842232274, 8.06714199568431]
    - [-0.07321163989312705, -2.6038176671515565, -2.6730911247107656]
    - [2.6916019624897842, 22.106942284683107, -22.12122364352777]
  model_fit: structured
  n_records: 128
  timings_s: {campaign_graph_s: 296.0376198940003, validation_graph_s: 47.62395011499984, read_bags_s: 13.33697886300024, fit_s: 0.010423557999729383, uncertainty_s: 0.38422159199990347}
  uncertainty:
    method: 'cluster-robust (CR1 sandwich by experiment, primary), least-squares covariance s^2 (Phi^T Phi)^-1 (A_se, A_ci95: assumes white residuals) and bootstrap over experiments (mfi_control.uncertainty)'
    level: 0.95
    n_bootstrap: 200
    input_lag: true
    state_names: [roll, pitch, yaw, w_x, w_y, w_z]
    input_names: [gamma, alpha_l, alpha_r]
    A_se:
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.012267035038293532, 0.013731632007377892, 0.011597851854997959, 0.0006845048976148159, 0.0008639853812528847, 0.0007840295078241939]
    - [0.011047539516341482, 0.012366537370424752, 0.01044488144631469, 0.0006164566157936827, 0.0007780945119286461, 0.0007060872446053159]
    - [0.012551868445402814, 0.014050472502870308, 0.011867147218441162, 0.000700398702561324, 0.0008840466184684511, 0.000802234216239117]
    B_se:
    - [0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0]
    - [0.09060557564296998, 0.06905330367948942, 0.06885784146481665]
    - [0.0815982569701556, 0.06218854831274787, 0.062012517467983155]
    - [0.09270938432476819, 0.07065668116213147, 0.07045668042870559]
    A_ci95:
    - - [1.0, 0.0, 0.0, 0.006666666666666667, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0, 0.006666666666666667, 0.0]
      - [0.0, 0.0, 1.0, 0.0, 0.0, 0.006666666666666667]
      - [-0.009027311060196006, -0.031034085451786233, -0.006257759912723652, 0.9971373651457281, -0.004347717874614021, -0.00443196205670085]
      - [-0.027006418691722336, -0.021632557457769944, -0.026371313178868316, -5.858005300640864e-05, 0.9982663046905283, -2.8011199566776177e-05]
      - [-0.028310440182379708, -0.036734988097018494, -0.002728629474724204, 3.2405365643080374e-05, -0.0003304366935339255, 0.9982537210493505]
    - - [1.0, 0.0, 0.0, 0.006666666666666667, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0, 0.006666666666666667, 0.0]
      - [0.0, 0.0, 1.0, 0.0, 0.0, 0.006666666666666667]
      - [0.03905858268409649, 0.022792922915049998, 0.03920498395493047, 0.9998205750388608, -0.0009609574137644978, -0.001358622860396681]
      - [0.01629914044790237, 0.026843378261232412, 0.014571869736266528, 0.0023578854769677185, 1.0013163791304251, 0.0027397999391723096]
      - [0.02089198000096884, 0.018341852045773814, 0.04378973282003451, 0.0027779178293206334, 0.003134962372171247, 1.0013984213913394]
    B_ci95:
    - - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [-33.52851794054527, -8.17632383045758, 7.9321831063601005]
      - [-0.23314128475587648, -2.7257049820953716, -2.7946334255386738]
      - [2.5098949081843562, 21.9684577343382, -22.25931619963828]
    - - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [-33.17335061042779, -7.905639854006967, 8.20210088500852]
      - [0.08671800496962236, -2.4819303522077414, -2.5515488238828574]
      - [2.8733090167952122, 22.245426835028013, -21.98313108741726]
    A_se_bootstrap:
    - [0.0, 0.0, 0.0, 5.2172298472793216e-18, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 5.2172298472793216e-18, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 5.2172298472793216e-18]
    - [0.01706850914510157, 0.016201222982465378, 0.014792281134273907, 0.000882815798790516, 0.0014375742039632545, 0.001404574074203851]
    - [0.009916004883858723, 0.00958896353077128, 0.009963656098435917, 0.0005393211639268133, 0.0006838072975708186, 0.0005905445555079823]
    - [0.015520357036718032, 0.017407468042944314, 0.02173692151390335, 0.00141102321406617, 0.0017805586772717242, 0.0011061168678591579]
    B_se_bootstrap:
    - [0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0]
    - [0.08397030110233435, 0.060978256415040115, 0.059730557235960054]
    - [0.0533364635780333, 0.04880374045593799, 0.05064412324308201]
    - [0.08316496244963549, 0.05310361085253833, 0.05468518840198954]
    A_ci95_bootstrap:
    - - [1.0, 0.0, 0.0, 0.006666666666666667, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0, 0.006666666666666667, 0.0]
      - [0.0, 0.0, 1.0, 0.0, 0.0, 0.006666666666666667]
      - [-0.01932501796259961, -0.03770470567568893, -0.009089751982053756, 0.9967545046440024, -0.005113848140353472, -0.005515907449235485]
      - [-0.023884658825029662, -0.013732659314936849, -0.0255330380837745, -4.840155286392045e-05, 0.9984299884414943, 3.069031435256586e-05]
      - [-0.03395297628086264, -0.04533871032009805, -0.02336143554031252, -0.001010859661110197, -0.0015003981735820697, 0.9977003365558232]
    - - [1.0, 0.0, 0.0, 0.006666666666666667, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0, 0.006666666666666667, 0.0]
      - [0.0, 0.0, 1.0, 0.0, 0.0, 0.006666666666666667]
      - [0.04568549157979709, 0.025378422124090676, 0.04555954799058951, 0.9999996133429111, 0.0006116947338804168, -0.0001705146838846091]
      - [0.013065052510962207, 0.020994822450979708, 0.012533142270381332, 0.0021081042262434875, 1.0009657999330497, 0.002348679779349169]
      - [0.0251301520938197, 0.020914286578632348, 0.06075028426175536, 0.004366881980978384, 0.004745776807508622, 1.0018045189857334]
    B_ci95_bootstrap:
    - - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [-33.517059741374645, -8.166448944749169, 7.9448402506691425]
      - [-0.17974072577990513, -2.7013040446926393, -2.7909281572482656]
      - [2.52896098611175, 22.018662811735606, -22.237294493627076]
    - - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [-33.19181252903585, -7.919937292647768, 8.188985896346901]
      - [0.024636487905247965, -2.4954703527579616, -2.5744072286707427]
      - [2.8390491348376887, 22.219561686024157, -22.031389339427193]
    A_se_cluster:
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.017869966167355245, 0.017324558018037804, 0.015125158181956413, 0.0009189360746205208, 0.0015606006017534044, 0.0014456396062327169]
    - [0.00972414635854208, 0.009951925953590172, 0.009800976543296402, 0.000521353139493271, 0.0006369193117249164, 0.0005924732910446848]
    - [0.01626214228135595, 0.01665766701487644, 0.02107461158057414, 0.0013804155541680858, 0.0016043151510967014, 0.0010891532767194087]
    B_se_cluster:
    - [0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0]
    - [0.08470619929886494, 0.06220983672133389, 0.060651022494140165]
    - [0.05519989319926473, 0.04725994772340921, 0.048794320946915264]
    - [0.08665836771659505, 0.0551299914421401, 0.056171091137828914]
    A_ci95_cluster:
    - - [1.0, 0.0, 0.0, 0.006666666666666667, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0, 0.006666666666666667, 0.0]
      - [0.0, 0.0, 1.0, 0.0, 0.0, 0.006666666666666667]
      - [-0.020008854281008827, -0.03807609103179162, -0.013171153276007784, 0.9966778884819434, -0.005713058617878389, -0.005728694021390122]
      - [-0.024412615765037032, -0.016900006044119266, -0.025109282759491352, 0.00012781933534622252, 0.9985430029984379, 0.000194668057552658]
      - [-0.0355824432736295, -0.04184499544123953, -0.020774928013453955, -0.001300403172387157, -0.0017421370766828154, 0.9976913700243306]
    - - [1.0, 0.0, 0.0, 0.006666666666666667, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0, 0.006666666666666667, 0.0]
      - [0.0, 0.0, 1.0, 0.0, 0.0, 0.006666666666666667]
      - [0.05004012590492226, 0.02983492849506582, 0.046118377318204, 1.0002800517026451, 0.0004043833294980286, -6.189089570854053e-05]
      - [0.013705337521240549, 0.022110826847573074, 0.013309839316874291, 0.0021714860886136184, 1.0010396808225157, 0.0025171206820516568]
      - [0.028163983092217876, 0.02345185938999779, 0.061836031358738164, 0.00411072636734954, 0.004546662755320124, 1.0019607724163582]
    B_ci95_cluster:
    - - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [-33.51695537537958, -8.162910881690237, 7.948268175970284]
      - [-0.18140144251414309, -2.6964454626006935, -2.7687262364167884]
      - [2.5217546828062223, 21.99888948698851, -22.231316959130226]
    - - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [-33.18491317559349, -7.919052802774374, 8.18601581539837]
      - [0.03497816272788959, -2.511189871702438, -2.5774560130047037]
      - [2.861449242173332, 22.214995082377705, -22.0111303279253]
    primary: cluster
    cluster_note: 'cluster-robust keys computed on the batch path with the same plan and seeds (its records equal the graph campaign''s: A and B agree to 3.2e-14)'
  validation:
    experiments: [/tmp/modelq2/identrun/validation/exp_0128/bag, /tmp/modelq2/identrun/validation/exp_0129/bag, /tmp/modelq2/identrun/validation/exp_0130/bag, /tmp/modelq2/identrun/validation/exp_0131/bag,
      /tmp/modelq2/identrun/validation/exp_0132/bag, /tmp/modelq2/identrun/validation/exp_0133/bag, /tmp/modelq2/identrun/validation/exp_0134/bag, /tmp/modelq2/identrun/validation/exp_0135/bag, /tmp/modelq2/identrun/validation/exp_0136/bag,
      /tmp/modelq2/identrun/validation/exp_0137/bag, /tmp/modelq2/identrun/validation/exp_0138/bag, /tmp/modelq2/identrun/validation/exp_0139/bag, /tmp/modelq2/identrun/validation/exp_0140/bag, /tmp/modelq2/identrun/validation/exp_0141/bag,
      /tmp/modelq2/identrun/validation/exp_0142/bag, /tmp/modelq2/identrun/validation/exp_0143/bag, /tmp/modelq2/identrun/validation/exp_0144/bag, /tmp/modelq2/identrun/validation/exp_0145/bag, /tmp/modelq2/identrun/validation/exp_0146/bag,
      /tmp/modelq2/identrun/validation/exp_0147/bag]
    sensors:
      n_experiments: 20
      n_wingbeats: 50
      nrmse_undefined: []
      median: {roll: 0.09118133814333698, pitch: 0.10612953615390047, yaw: 0.19388394790999497, w_x: 0.05844295696480716, w_y: 0.05806715862309088, w_z: 0.080125090925141}
      p90: {roll: 0.23156005867019452, pitch: 0.21089266169696222, yaw: 0.3490040913472511, w_x: 0.08475154097237378, w_y: 0.08827194326671074, w_z: 0.11919450729954432}
      worst: {roll: 0.3943018831560217, pitch: 0.4744725655067276, yaw: 0.39219999171520514, w_x: 0.092048571668108, w_y: 0.12925678018287307, w_z: 0.1510642956995878}
      median_experiment: 7
      angles_within_target: false
      targets: {median: 0.1, p90: 0.2}
      median_with_input_lag_term: {roll: 0.0900320316068271, pitch: 0.12221057967761342, yaw: 0.21934225367307553, w_x: 0.04839153353956939, w_y: 0.05731250506282565, w_z: 0.06442152349056862}
    truth:
      n_experiments: 20
      n_wingbeats: 50
      nrmse_undefined: []
      median: {roll: 0.024376030625689507, pitch: 0.018022883654495753, yaw: 0.045734048763036994, w_x: 0.0498139673812525, w_y: 0.03072473975209776, w_z: 0.050495639456078836}
      p90: {roll: 0.05423989805211794, pitch: 0.13069329070185848, yaw: 0.10010639427688424, w_x: 0.05808218700996823, w_y: 0.048349316053436564, w_z: 0.09632478575872087}
      worst: {roll: 0.0872314058214432, pitch: 0.1366387883159756, yaw: 0.4640670981267987, w_x: 0.07058370850492855, w_y: 0.05364847215317275, w_z: 0.1519655259757036}
      median_experiment: 3
      angles_within_target: true
      targets: {median: 0.1, p90: 0.2}
      median_with_input_lag_term: {roll: 0.03964868923871276, pitch: 0.04857797498163528, yaw: 0.09724587249330702, w_x: 0.03027799519449617, w_y: 0.021333584632137872, w_z: 0.0511442755692631}
