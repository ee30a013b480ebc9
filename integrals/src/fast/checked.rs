//! The default precision's path for kernels of one piece (the Wendland functions, `poly6`)
//! and for the B-splines as sums of one-zone parts ([`checked_in_parts`]):
//! [`super::one_zone`]'s chords with every quantity in double-double, so that the result is
//! right to the last digit at a fraction of the general path's cost. One pair has its three
//! edges in lanes ([`checked`]); the batch entry points put four pairs in the lanes, one edge
//! at a time ([`checked4`], [`barycentric4`]: the same operations lane by lane, so the same
//! bits).
//!
//! The checks are the fast path's own ([`super::prepare`], [`super::one_zone::meets`]: the
//! same outcomes for triangles beyond the support, containing it, small elements, slivers
//! and particles on an edge's line, which go to the general path). For a triangle with
//! chords, everything the `f64` fast path rounds is kept to about 106 bits:
//! - the frame `u = (v − x)/h`, `w = (vⱼ − vᵢ)/h` from the input coordinates (no
//!   `vertex_crosses` needed for huge triangles: the cross products are double-double
//!   anyway);
//! - each chord's line distance `d`, its ends `a`, `b` (clipped at `±√(1 − d²)`), its
//!   direction and its angle's `(y, x)`;
//! - the chord sums, by [`super::compensated::chord_sums`];
//! - the assembly of [`super::one_zone::assemble`], each chord's angle by a double-double
//!   `atan2` in lanes ([`atan2_lanes`]), and the barycentric weights ([`barycentric`]).
//!
//! What is left at `f64` precision is below `1e-20` absolute (the tail of the `atan` series
//! beyond `r⁵`). The result also carries the magnitudes of the terms it was summed from
//! ([`Checked::scale`]): the caller's check that the double-double cancellation left the
//! digits it promises (it fails only for results below ~1e-16, the deepest grazing caps,
//! which the general path's direct forms take).

use super::compensated::{
    add2, add2n, chord_sums, div2, mul2, mul2n, rsqrt2, splat_pair, sqrt2, two_prod, two_sum, Two,
};
use super::one_zone::{edge_lanes, meets, Meets, PartDD, Piece, Whole};
use super::pairs::PairRef;
use super::{prepare, Status, F4};
use crate::dd::DD;
use crate::edge::{Primitives, Terms};
use crate::geometry::Triangle;
use crate::kernel::Kernel;
use crate::math::{Point, Real, Vector};
use crate::results::TriangleIntegrals;

/// The outcome of [`checked`]: its [`Status`]; for [`Status::Edges`] the primitives
/// (orientation applied), the frame (for the barycentric weights), and the magnitudes of the
/// terms of the values and of the gradients (`h·G`).
pub(crate) struct Checked {
    pub status: Status,
    pub p: Primitives<DD>,
    pub frame: Frame,
    pub scale: [Real; 2],
}

/// `atan(k/256)`, `k = 0 … 256`, in double-double (computed with mpmath at 200 bits).
#[allow(clippy::approx_constant)]
const ATAN_256THS: [DD; 257] = [
    DD::new(0.0, 0.0),
    DD::new(0.0039062301319669718, 7.023852623639644e-20),
    DD::new(0.007812341060101111, 1.5247608492487475e-19),
    DD::new(0.01171821360239413, -6.273343792255743e-19),
    DD::new(0.015623728620476831, -4.913600136566304e-19),
    DD::new(0.019528767041413708, -9.79999553454267e-19),
    DD::new(0.023433209879467586, -1.0946924642180502e-18),
    DD::new(0.027336938257824413, -8.161081656713939e-19),
    DD::new(0.031239833430268277, -1.188442711587748e-18),
    DD::new(0.03514177680279678, 2.6588515081819636e-18),
    DD::new(0.03904264995516699, 6.271263374213089e-19),
    DD::new(0.04294233466236217, 2.0309529788732215e-18),
    DD::new(0.046840712915969654, -1.655677442254952e-19),
    DD::new(0.05073766694546022, 2.0746227103241065e-18),
    DD::new(0.05463307923935948, -2.6698003590189837e-18),
    DD::new(0.05852683256630177, -2.482711814077836e-19),
    DD::new(0.06241880999595735, -1.5490756308295046e-18),
    DD::new(0.06630889491982349, -4.885923989304001e-19),
    DD::new(0.07019697107187052, -1.798192160322046e-18),
    DD::new(0.07408292254903373, 1.35448289530323e-19),
    DD::new(0.0779666338315423, 5.804551873143357e-18),
    DD::new(0.08184798980307655, 1.7384613138337837e-18),
    DD::new(0.08572687577074481, 5.347194143502951e-18),
    DD::new(0.08960317748487175, -1.080825883551364e-18),
    DD::new(0.09347678115858947, -6.2844725995420954e-18),
    DD::new(0.09734757348722367, 2.515065895443577e-18),
    DD::new(0.10121544166746667, 5.681202558623414e-18),
    DD::new(0.10508027341632953, 3.0363193185774176e-18),
    DD::new(0.10894195698986579, 6.8267122072409585e-18),
    DD::new(0.11280038120165939, 1.8672415475943625e-18),
    DD::new(0.11665543544106935, 5.487925812108699e-18),
    DD::new(0.12050700969122456, -5.3252909626225655e-19),
    DD::new(0.12435499454676144, -3.1253241424539383e-18),
    DD::new(0.12819928123129815, -1.122627366687621e-17),
    DD::new(0.13203976161463876, -1.2769254007099595e-17),
    DD::new(0.1358763282297013, 9.86104204856031e-18),
    DD::new(0.13970887428916365, -2.9579864247315813e-18),
    DD::new(0.14353729370182122, 1.0311512692951939e-17),
    DD::new(0.14736148108865163, 5.409599147666298e-18),
    DD::new(0.15118133179858007, -1.1438063627803974e-17),
    DD::new(0.15499674192394097, 9.585415594114324e-18),
    DD::new(0.15880760831563107, 7.789868874645659e-18),
    DD::new(0.16261382859794857, 7.784470643106252e-18),
    DD::new(0.16641530118311493, 7.593669876335897e-18),
    DD::new(0.1702119252854744, -3.541164079802125e-18),
    DD::new(0.1740036009353677, -1.6981781437118554e-18),
    DD::new(0.17779022899267607, -4.029582100854422e-18),
    DD::new(0.18157171116003218, -4.700236867699079e-18),
    DD::new(0.18534794999569476, 4.180692268843079e-18),
    DD::new(0.189118848926084, -4.696861213866266e-18),
    DD::new(0.19288431225797467, -7.414590176247246e-18),
    DD::new(0.196644245190345, -7.297816282866997e-18),
    DD::new(0.2003985538258785, 3.1399542871844493e-18),
    DD::new(0.20414714518211702, -7.316621950928638e-18),
    DD::new(0.207889927202263, 7.333160666520898e-18),
    DD::new(0.21162680876562978, -5.281015456230865e-18),
    DD::new(0.21535769969773805, 4.738160130078733e-19),
    DD::new(0.21908251078005778, -7.069098475032516e-18),
    DD::new(0.22280115375939452, -5.498822172446843e-18),
    DD::new(0.22651354135691962, 8.883008211437857e-18),
    DD::new(0.23021958727684372, 1.2313404529142703e-17),
    DD::new(0.23391920621473344, -1.1658443423656243e-18),
    DD::new(0.23761231386547124, 1.058231431371113e-17),
    DD::new(0.24129882693085883, -5.562837754561895e-18),
    DD::new(0.24497866312686414, 1.0698755618734451e-17),
    DD::new(0.24865174119051325, 2.107958868962505e-18),
    DD::new(0.2523179808864272, -1.9471162027087266e-17),
    DD::new(0.25597730301300553, -2.3815933656741265e-18),
    DD::new(0.2596296294082575, 1.9238754924615304e-17),
    DD::new(0.2632748829552824, 1.776801801330172e-17),
    DD::new(0.26691298758740045, -1.809450026578138e-17),
    DD::new(0.2705438682929366, -2.0460008028967588e-17),
    DD::new(0.2741674511196588, 8.261353575163773e-18),
    DD::new(0.27778366317887326, -1.0343413608941548e-17),
    DD::new(0.28139243264917846, -7.594730074283234e-18),
    DD::new(0.2849936887798813, -6.141912287116314e-18),
    DD::new(0.2885873618940774, -1.428369957377257e-17),
    DD::new(0.29217338339139876, 5.458927816182506e-19),
    DD::new(0.29575168575043154, 1.1955271549785761e-17),
    DD::new(0.29932220253080744, -2.3059421964721466e-17),
    DD::new(0.3028848683749714, -1.1010827903001369e-17),
    DD::new(0.3064396190096301, -1.6442105305899356e-17),
    DD::new(0.30998639124688343, 1.4934173643675254e-17),
    DD::new(0.3135251229850439, -2.346127315640644e-17),
    DD::new(0.31705575320914703, -1.893928924292642e-17),
    DD::new(0.320578221991157, 1.551269981382109e-17),
    DD::new(0.3240924704898717, -1.31421892240624e-17),
    DD::new(0.32759844095053087, -5.4973396771867605e-18),
    DD::new(0.3310960767041321, -7.952610375793799e-18),
    DD::new(0.334585322166459, -1.3844554355290178e-17),
    DD::new(0.33806612283682547, 1.4946671397270723e-17),
    DD::new(0.3415384252965417, 1.3283039039890287e-17),
    DD::new(0.34500217720710513, -2.2938804755578304e-17),
    DD::new(0.34845732730812207, -2.7443919177103086e-17),
    DD::new(0.3519038254149648, -1.9886237545562348e-18),
    DD::new(0.35534162241616835, -5.716063685082834e-18),
    DD::new(0.35877067027057225, -2.4623815582638635e-17),
    DD::new(0.3621909220042122, -2.568398854668364e-17),
    DD::new(0.3656023317069669, -3.232740235706072e-18),
    DD::new(0.3690048545289644, 7.441265623833427e-19),
    DD::new(0.3723984466767542, 1.9612311504845653e-17),
    DD::new(0.37578306540924894, -2.6434119355356322e-17),
    DD::new(0.3791586690334418, 2.5555409686140026e-17),
    DD::new(0.38252521689990515, -1.983066437752573e-17),
    DD::new(0.38588266939807375, 2.378822732491941e-17),
    DD::new(0.3892309879513207, 1.799997793096525e-17),
    DD::new(0.3925701350118286, 1.4769733768267405e-17),
    DD::new(0.3959000740552629, 1.1140317733035456e-17),
    DD::new(0.39922076957525254, 2.246598105617042e-17),
    DD::new(0.4025321870776825, 2.9707927140645856e-18),
    DD::new(0.4058342930748041, -2.4728071815164154e-17),
    DD::new(0.4091270550791683, 5.221819044782791e-18),
    DD::new(0.4124104415973873, -1.587652227770689e-17),
    DD::new(0.4156844221237294, 2.048201763589708e-18),
    DD::new(0.41894896713355284, 2.7554871436380083e-17),
    DD::new(0.4222040480765836, -2.1850819925952256e-17),
    DD::new(0.42544963737004227, 2.3315530741892885e-17),
    DD::new(0.4286857083916258, -6.211465955932945e-18),
    DD::new(0.4319122354723482, 1.8301439937795217e-17),
    DD::new(0.43512919388924687, -1.794804879942401e-17),
    DD::new(0.43833655985795783, -2.494277030626541e-17),
    DD::new(0.44153431052516673, -2.3499648816274468e-17),
    DD::new(0.44472242396093936, -2.0205282713454678e-17),
    DD::new(0.4479008791509373, 6.861394961157912e-19),
    DD::new(0.4510696559885235, -2.2703795229420475e-17),
    DD::new(0.4542287352667625, 2.419962819152306e-17),
    DD::new(0.4573780986703208, 1.0659281558975183e-17),
    DD::new(0.4605177287672711, -8.676149527392704e-18),
    DD::new(0.4636476090008061, 2.2698777452961687e-17),
    DD::new(0.4667677236808665, 8.774805041066052e-18),
    DD::new(0.46987805797568694, -4.052709832737995e-18),
    DD::new(0.4729785979032656, 2.1292986758694782e-18),
    DD::new(0.4760693303227612, 1.4654487332256713e-17),
    DD::new(0.47915024292582253, 8.231763465984065e-18),
    DD::new(0.48222132422785374, -6.892698180647022e-18),
    DD::new(0.4852825635592213, -1.64393548095608e-17),
    DD::new(0.48833395105640554, -1.1373236189329585e-17),
    DD::new(0.4913754776531019, 4.453494296139168e-18),
    DD::new(0.49440713507127537, -2.484649204493573e-17),
    DD::new(0.49742891581217225, 8.525354322223967e-18),
    DD::new(0.5004408131472942, -4.7181675085518756e-17),
    DD::new(0.5034428211093364, 3.444557385016689e-17),
    DD::new(0.5064349344830967, 2.1662702888915918e-17),
    DD::new(0.5094171487963564, -3.0848182682122615e-17),
    DD::new(0.5123894603107377, -2.5462781472855804e-17),
    DD::new(0.5153518660125433, 2.3800909493231498e-17),
    DD::new(0.518304363603578, -1.4859314226587844e-17),
    DD::new(0.5212469514919582, 1.4276474949278642e-17),
    DD::new(0.5241796287829132, 5.520094119641666e-18),
    DD::new(0.5271023952695796, -2.1001397024284556e-17),
    DD::new(0.5300152514237931, 3.230433670398613e-20),
    DD::new(0.5329181983868821, 3.922238549959929e-17),
    DD::new(0.5358112379604637, -4.0637956834825575e-18),
    DD::new(0.5386943725972466, 3.307532465756548e-17),
    DD::new(0.541567605391845, -3.5958145539643824e-17),
    DD::new(0.5444309400716031, 2.2010784819726902e-17),
    DD::new(0.5472843809874369, 4.923709671396255e-17),
    DD::new(0.5501279331046931, -4.575619500051316e-17),
    DD::new(0.5529616019940283, -7.85800765242264e-18),
    DD::new(0.5557853938223135, 1.6085957897535705e-17),
    DD::new(0.5585993153435624, -5.4556305485916264e-18),
    DD::new(0.5614033738898894, 1.975399899665794e-17),
    DD::new(0.5641975773624976, -4.088689784609966e-17),
    DD::new(0.5669819342227005, 5.1047233888378274e-17),
    DD::new(0.5697564534829784, 1.2255062085054184e-17),
    DD::new(0.5725211446980724, 3.715193834448708e-17),
    DD::new(0.5752760179561178, 6.3047065262415604e-18),
    DD::new(0.5780210838698195, 3.510071128971361e-17),
    DD::new(0.5807563535676704, -1.441464378193067e-17),
    DD::new(0.5834818386852149, 4.884839024143066e-17),
    DD::new(0.5861975513563606, -2.246359256161595e-18),
    DD::new(0.5889035042047381, -2.7014448784634766e-17),
    DD::new(0.5915997103351114, 4.920495453686772e-17),
    DD::new(0.5942861833248413, -1.726277475188595e-17),
    DD::new(0.5969629372154015, 3.4780325041179635e-17),
    DD::new(0.5996299865039514, 3.7927987239941396e-17),
    DD::new(0.6022873461349642, 2.950430737228402e-17),
    DD::new(0.604935031491914, 5.2445781551086534e-17),
    DD::new(0.6075730583890224, -4.546482020514537e-18),
    DD::new(0.6102014430630652, -4.765666226613595e-17),
    DD::new(0.6128202021652414, -3.1552061848586226e-17),
    DD::new(0.6154293527531051, -1.6456607689651068e-17),
    DD::new(0.6180289122825618, -5.217936253827864e-17),
    DD::new(0.6206188985999295, 3.262356505228588e-17),
    DD::new(0.6231993299340659, 2.672403885140095e-17),
    DD::new(0.6257702248885632, -4.627872962170745e-17),
    DD::new(0.6283316024340097, 8.602534936248055e-18),
    DD::new(0.630883481900322, -2.982469351720448e-17),
    DD::new(0.6334258829691446, -2.7290767436015276e-17),
    DD::new(0.6359588256663214, 3.052986148574292e-17),
    DD::new(0.6384823303544376, -8.503543139790755e-18),
    DD::new(0.6409964177254321, -5.670324423342266e-18),
    DD::new(0.6435011087932844, 1.5834785051444286e-17),
    DD::new(0.6459964248867716, 4.7060492476672525e-17),
    DD::new(0.6484823876423006, -4.8645153510305985e-17),
    DD::new(0.6509590189968124, 1.3109589248510867e-17),
    DD::new(0.6534263411807619, 3.5800634857340095e-17),
    DD::new(0.6558843767111708, 2.542876610502698e-17),
    DD::new(0.658333148384756, 1.582190586223303e-17),
    DD::new(0.6607726792711327, -4.602537607110094e-18),
    DD::new(0.6632029927060933, -3.076054864429649e-17),
    DD::new(0.665624112284961, 4.2738860488085e-17),
    DD::new(0.6680360618560202, 4.436835183629535e-17),
    DD::new(0.6704388655140214, -5.3126256016577694e-17),
    DD::new(0.6728325475937632, -1.899315009714705e-17),
    DD::new(0.6752171326637499, -3.0684939906409805e-17),
    DD::new(0.6775926455199252, 4.023193265647988e-17),
    DD::new(0.6799591111794819, -3.314834093773867e-17),
    DD::new(0.6823165548747481, 6.943223671560008e-18),
    DD::new(0.684665002047149, -1.4526479298351666e-17),
    DD::new(0.687004478341245, -5.919903342770666e-18),
    DD::new(0.6893350095988459, -5.1577704922621107e-17),
    DD::new(0.6916566218531999, -8.117151192285796e-18),
    DD::new(0.6939693413232598, 4.479753667662925e-17),
    DD::new(0.6962731944080236, -6.676326953941976e-18),
    DD::new(0.69856820768095, -1.0224714901136007e-17),
    DD::new(0.7008544078844502, -1.987626234335816e-17),
    DD::new(0.7031318219244538, -5.402727214293255e-18),
    DD::new(0.705400476865049, 5.1314774085494894e-17),
    DD::new(0.7076603999231981, -5.450417756442807e-17),
    DD::new(0.7099116184635249, -4.597166450584887e-17),
    DD::new(0.7121541599931787, 2.4319562153162403e-17),
    DD::new(0.714388052156769, -6.065199961989827e-18),
    DD::new(0.7166133227313746, 3.9159567617811664e-17),
    DD::new(0.7188299996216245, -2.1478388444456983e-17),
    DD::new(0.7210381108548516, 3.7822144001251514e-17),
    DD::new(0.7232376845763179, 5.4825900866114946e-18),
    DD::new(0.7254287490445107, 2.0349080164403786e-17),
    DD::new(0.7276113326265107, 2.569325697391839e-18),
    DD::new(0.7297854637934291, 5.3591253081675625e-17),
    DD::new(0.7319511711159166, 3.0500950191971875e-17),
    DD::new(0.7341084832597397, 4.024000908903646e-17),
    DD::new(0.7362574289814281, 3.473937648299457e-17),
    DD::new(0.7383980371239895, 7.474905635585765e-18),
    DD::new(0.7405303366126927, -5.0144719711844464e-17),
    DD::new(0.7426543564509179, 4.805586306945881e-17),
    DD::new(0.7447701257160751, 3.708315849135547e-17),
    DD::new(0.7468776735555875, -4.945805645188297e-17),
    DD::new(0.7489770291829414, 5.5225132122615064e-17),
    DD::new(0.7510682218738024, -2.7858555371462095e-17),
    DD::new(0.7531512809621944, -2.4256934659182068e-17),
    DD::new(0.7552262358367449, 1.7649411208306947e-17),
    DD::new(0.7572931159369924, 8.267789465700113e-18),
    DD::new(0.759351950749758, -1.312492434688518e-18),
    DD::new(0.7614027698055784, 9.850030332752822e-18),
    DD::new(0.7634456026752018, 2.799065945269786e-17),
    DD::new(0.7654804789661445, 1.4471913247374173e-17),
    DD::new(0.7675074283193083, -4.1581811779023136e-18),
    DD::new(0.7695264804056583, -3.704991905602721e-17),
    DD::new(0.7715376649229596, -2.945771875710526e-17),
    DD::new(0.7735410115925735, 4.84248858844057e-17),
    DD::new(0.7755365501563117, -2.3424017592071895e-17),
    DD::new(0.7775243103733478, -2.6676490951944502e-17),
    DD::new(0.7795043220171863, 1.2932146484567986e-17),
    DD::new(0.7814766148726883, 3.907463295560081e-17),
    DD::new(0.7834412187331518, 8.535617568032143e-18),
    DD::new(std::f64::consts::FRAC_PI_4, 3.061616997868383e-17),
];

/// `−1/3` and `1/5` in double-double.
const MINUS_THIRD: DD = DD::new(-0.3333333333333333, -1.850371707708594e-17);
const FIFTH: DD = DD::new(0.2, -1.1102230246251566e-17);

/// The frame `u = (v − x)/h`, `w = (vⱼ − vᵢ)/h` in double-double lanes (the differences
/// exact, times `1/h` to about 106 bits), lane `i` for edge `i` (from vertex `i` to `j = i + 1`;
/// lane 3 repeats lane 0): `p = uᵢ`, `q = uⱼ`, `w = wᵢ`, `wn = wⱼ`; and the doubled signed area
/// `wᵢ × wⱼ` (every lane's is the same area; lane 2's, `w₂ × w₀`, is the one kept).
#[derive(Clone, Copy)]
pub(crate) struct Frame {
    px: Two,
    py: Two,
    qx: Two,
    qy: Two,
    wx: Two,
    wy: Two,
    wnx: Two,
    wny: Two,
    area: Two,
}

impl Frame {
    const ZERO: Frame = {
        let z = (F4::ZERO, F4::ZERO);
        Frame {
            px: z,
            py: z,
            qx: z,
            qy: z,
            wx: z,
            wy: z,
            wnx: z,
            wny: z,
            area: z,
        }
    };

    /// One pair's frame, edge `i` in lane `i`, scaled by `ih` (`1/h`, or `1/(hb)` for a
    /// part at radius `b`).
    #[inline]
    #[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
    fn new(tri: &Triangle, x: Point, ih: DD) -> Frame {
        let v = &tri.vertices;
        let lanes = |c: fn(&Point) -> Real, o: usize| {
            F4::from([
                c(&v[o % 3]),
                c(&v[(o + 1) % 3]),
                c(&v[(o + 2) % 3]),
                c(&v[o % 3]),
            ])
        };
        Frame::from_lanes(
            [lanes(|p| p.x, 0), lanes(|p| p.x, 1), lanes(|p| p.x, 2)],
            [lanes(|p| p.y, 0), lanes(|p| p.y, 1), lanes(|p| p.y, 2)],
            F4::splat(x.x),
            F4::splat(x.y),
            splat_pair((ih.hi, ih.lo)),
        )
    }

    /// The frame from an edge's vertices `i`, `j = i + 1`, `j + 1` in lanes (`x`, `y`),
    /// the particle `(ox, oy)` and `1/h`.
    #[inline]
    #[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
    fn from_lanes(x: [F4; 3], y: [F4; 3], ox: F4, oy: F4, ih: Two) -> Frame {
        let diff = |a: F4, b: F4| mul2n(two_sum(a, -b), ih);
        let (wx, wy, wnx, wny) = (
            diff(x[1], x[0]),
            diff(y[1], y[0]),
            diff(x[2], x[1]),
            diff(y[2], y[1]),
        );
        Frame {
            px: diff(x[0], ox),
            py: diff(y[0], oy),
            qx: diff(x[1], ox),
            qy: diff(y[1], oy),
            wx,
            wy,
            wnx,
            wny,
            area: sub2(mul2n(wx, wny), mul2n(wy, wnx)),
        }
    }

    /// One pair's doubled area (lane 2's, `w₂ × w₀`).
    #[inline(always)]
    fn area2(&self) -> DD {
        lane(&self.area, 2)
    }
}

/// `v` in every lane.
#[inline(always)]
fn splat2(v: Real) -> Two {
    splat_pair((v, 0.0))
}

/// Four double-doubles as `(hi, lo)` lanes.
#[inline(always)]
fn lanes_of(v: [DD; 4]) -> Two {
    (
        F4::from([v[0].hi, v[1].hi, v[2].hi, v[3].hi]),
        F4::from([v[0].lo, v[1].lo, v[2].lo, v[3].lo]),
    )
}

#[inline(always)]
fn neg2(x: Two) -> Two {
    (-x.0, -x.1)
}

#[inline(always)]
fn sub2(x: Two, y: Two) -> Two {
    add2n(x, neg2(y))
}

/// `m ? a : b`, lane by lane.
#[inline(always)]
fn sel2(m: F4, a: Two, b: Two) -> Two {
    (m.select(a.0, b.0), m.select(a.1, b.1))
}

/// `v` clamped to `[−t, t]` (by the hi parts: at a tie the chord's end moves by less than an
/// ulp of `t`, where the kernel and its derivatives vanish).
#[inline(always)]
fn clamp2(v: Two, t: Two) -> Two {
    let lo = v.0.simd_lt(-t.0);
    let hi = v.0.simd_gt(t.0);
    sel2(lo, neg2(t), sel2(hi, t, v))
}

/// Lane `k` as a normalised double-double.
#[inline(always)]
fn lane(v: &Two, k: usize) -> DD {
    let (s, e) = crate::dd::two_sum(v.0.to_array()[k], v.1.to_array()[k]);
    DD::new(s, e)
}

/// The sums of lanes 0–2 of four values, as double-doubles (one transposition, the sums in
/// lanes).
#[inline]
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
fn reduce4(a: Two, b: Two, c: Two, d: Two) -> [DD; 4] {
    let (ah, bh, ch, dh) = (
        a.0.to_array(),
        b.0.to_array(),
        c.0.to_array(),
        d.0.to_array(),
    );
    let (al, bl, cl, dl) = (
        a.1.to_array(),
        b.1.to_array(),
        c.1.to_array(),
        d.1.to_array(),
    );
    let col = |k: usize| {
        (
            F4::from([ah[k], bh[k], ch[k], dh[k]]),
            F4::from([al[k], bl[k], cl[k], dl[k]]),
        )
    };
    let (c0, c1, c2) = (col(0), col(1), col(2));
    let s = add2(add2(c0, c1), c2);
    let (hi, lo) = two_sum(s.0, s.1);
    let (hi, lo) = (hi.to_array(), lo.to_array());
    [0, 1, 2, 3].map(|k| DD::new(hi[k], lo[k]))
}

/// The three chords in lanes (edge `i` in lane `i`; lane 3 a copy of edge 0, never live),
/// double-double: the edge's direction `e`, the cross product `u × w` from the vertex
/// nearer the particle (its sign says the particle's side), the line's signed distance `d`,
/// the ends `a`, `b` clipped at `±√(1 − d²)` and the angle's `(y, x) = (d (b − a),
/// d² + ab)` (the fast path's `edge_terms` and `chord`: each end's abscissa from its own
/// vertex). Lanes not in `live` get the empty chord (`d = 0`, `a = b = 1`, `(y, x) = (0,
/// 1)`), whose sums are zero.
struct ChordLanes {
    ex: Two,
    ey: Two,
    cr: Two,
    d: Two,
    a: Two,
    b: Two,
    y: Two,
    x: Two,
}

#[inline(always)]
fn chord_lanes(f: &Frame, live: F4) -> ChordLanes {
    let (px, py, qx, qy, wx, wy) = (f.px, f.py, f.qx, f.qy, f.wx, f.wy);
    let il = rsqrt2(add2n(mul2n(wx, wx), mul2n(wy, wy)));
    let (ex, ey) = (mul2n(wx, il), mul2n(wy, il));
    let near = (px.0 * px.0 + py.0 * py.0).simd_le(qx.0 * qx.0 + qy.0 * qy.0);
    let (nx, ny) = (sel2(near, px, qx), sel2(near, py, qy));
    let cr = sub2(mul2n(nx, wy), mul2n(ny, wx));
    let d = mul2n(cr, il);
    let d2 = mul2n(d, d);
    // (Not live: d² may exceed 1; the lanes are replaced below.)
    // (√ of a non-positive `1 − d²` is 0: a chord's line at or beyond the support circle in
    // double-double, though not in `f64`, gives an empty chord.)
    let t = sqrt2(sub2(splat2(1.0), d2));
    let a = clamp2(mul2n(add2n(mul2n(px, wx), mul2n(py, wy)), il), t);
    let b = clamp2(mul2n(add2n(mul2n(qx, wx), mul2n(qy, wy)), il), t);
    let (y, x) = (mul2n(d, sub2(b, a)), add2n(d2, mul2n(a, b)));
    ChordLanes {
        ex,
        ey,
        cr,
        d: sel2(live, d, splat2(0.0)),
        a: sel2(live, a, splat2(1.0)),
        b: sel2(live, b, splat2(1.0)),
        y: sel2(live, y, splat2(0.0)),
        x: sel2(live, x, splat2(1.0)),
    }
}

/// `atan2(y, x)` in `(−π, π]` to about 106 bits, lane by lane, for `x > 0` or `y ≠ 0`
/// (where `max(|x|, |y|)` has a positive hi part): folded into the first octant (`n/m`,
/// `n = min(|x|, |y|) ≤ m = max`, by the hi parts), reduced by the nearest 256th `c`
/// (`atan(n/m) = atan c + atan r`, `r = (n − cm)/(m + cn)`: one division, `|r| ≤ 1/512`
/// but for rounding), and `atan r = r − r³/3 + r⁵/5 + t`, the first three terms in
/// double-double and the rest of the Taylor series, `|t| ≤ 1.6e-20`, in `f64` (cut at `r¹⁵`,
/// whose successor is below 1e-40).
#[inline]
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
pub(crate) fn atan2_lanes(y: Two, x: Two) -> Two {
    let z = F4::splat(0.0);
    let (xneg, yneg) = (x.0.simd_lt(z), y.0.simd_lt(z));
    let (ax, ay) = (sel2(xneg, neg2(x), x), sel2(yneg, neg2(y), y));
    let swap = ax.0.simd_lt(ay.0);
    let (num, den) = (sel2(swap, ax, ay), sel2(swap, ay, ax));
    let k = (num.0 / den.0 * F4::splat(256.0))
        .round()
        .max(z)
        .min(F4::splat(256.0));
    let cst = k * F4::splat(1.0 / 256.0);
    let scale = |v: Two| {
        let (p, e) = two_prod(v.0, cst);
        (p, e + v.1 * cst)
    };
    let r = div2(sub2(num, scale(den)), add2n(den, scale(num)));
    let r2 = mul2(r, r);
    let r3 = mul2(r2, r);
    let r5 = mul2(r3, r2);
    let t = [-1.0 / 7.0, 1.0 / 9.0, -1.0 / 11.0, 1.0 / 13.0, -1.0 / 15.0];
    let tail = t.iter().rev().fold(z, |acc, &c| acc * r2.0 + F4::splat(c)) * (r5.0 * r2.0);
    let odd = add2(
        add2(
            mul2(r3, splat_pair((MINUS_THIRD.hi, MINUS_THIRD.lo))),
            mul2(r5, splat_pair((FIFTH.hi, FIFTH.lo))),
        ),
        (tail, z),
    );
    let ka = k.to_array();
    let at = |l: usize| ATAN_256THS[ka[l] as usize];
    let (t0, t1, t2, t3) = (at(0), at(1), at(2), at(3));
    let table = lanes_of([t0, t1, t2, t3]);
    let a = add2n(table, add2(r, odd));
    let a = sel2(
        swap,
        sub2(splat_pair((DD::FRAC_PI_2.hi, DD::FRAC_PI_2.lo)), a),
        a,
    );
    let a = sel2(xneg, sub2(splat_pair((DD::PI.hi, DD::PI.lo)), a), a);
    sel2(yneg, neg2(a), a)
}

/// What the chords of one edge per lane contribute ([`edge_sums`]): the eight sums the
/// primitives are assembled from ([`finish`]: `M0` by chord, `ey m1`, `ex m1`, `d w`,
/// `ey w`, `ex w`, and `G1`'s two double-angle sums; those `TM` does not need are zero), the
/// magnitudes of the terms (values, angles, gradients: hi parts), the cross products `u × w`
/// (the particle's side) and where an angle's `(y, x)` is zero.
struct EdgeSums {
    q: [Two; 8],
    sv: F4,
    st: F4,
    sg: F4,
    cr: Two,
    no_angle: F4,
}

/// One edge per lane: its chord ([`chord_lanes`]), sums ([`chord_sums`]) and, in the lanes
/// not `whole` (a triangle inside the support needs no angles), its angle.
#[inline]
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
fn edge_sums<P: Piece, const TM: u8>(f: &Frame, live: F4, whole: F4) -> EdgeSums {
    let terms = Terms::from_bits(TM);
    let zf = F4::splat(0.0);
    let z = (zf, zf);
    let c = chord_lanes(f, live);
    // (The angles first: their chain of divisions overlaps the recurrence's.)
    let angles = (!whole.all()).then(|| {
        // −F(1) θ (the winding number times the disc, `2π F(1)`, in `finish`).
        let den = c.x.0.abs().max(c.y.0.abs());
        let t = mul2(atan2_lanes(c.y, c.x), splat_pair((P::F1, P::F1_LO)));
        (t, den.simd_le(zf) & !whole)
    });
    let [m0s, m1s, ws, fs] = chord_sums::<P, TM>(live, c.d, c.a, c.b);
    let (m0l, st, no_angle) = match angles {
        None => (m0s, zf, zf.simd_ne(zf)),
        Some((t, no_angle)) => (
            sel2(whole, m0s, sub2(m0s, t)),
            whole.select(zf, t.0.abs()),
            no_angle,
        ),
    };
    let dw = if terms.g1 { mul2(c.d, ws) } else { z };
    let (m1y, m1x) = if terms.m1 {
        (mul2(c.ey, m1s), mul2(c.ex, m1s))
    } else {
        (z, z)
    };
    let (g0y, g0x) = if terms.g0 || terms.g1 {
        (mul2(c.ey, ws), mul2(c.ex, ws))
    } else {
        (z, z)
    };
    // As `one_zone::assemble`: −Σ (d A ν⊗ν + ΔF e⊗ν) + M0 I by the double angle of ν.
    let (gq, gr) = if terms.g1 {
        let c2 = sub2(mul2(c.ex, c.ex), mul2(c.ey, c.ey));
        let s2 = mul2(add2(c.ex, c.ex), c.ey);
        (
            sub2(mul2(fs, s2), mul2(dw, c2)),
            add2(mul2(dw, s2), mul2(fs, c2)),
        )
    } else {
        (z, z)
    };
    EdgeSums {
        q: [m0l, m1y, m1x, dw, g0y, g0x, gq, gr],
        sv: m0s.0.abs() + m1s.0.abs(),
        st,
        sg: ws.0.abs() * (F4::splat(1.0) + c.d.0.abs()) + fs.0.abs(),
        cr: c.cr,
        no_angle,
    }
}

/// The primitives of one pair from its eight sums over the edges ([`EdgeSums::q`], each
/// normalised), whether no angles were needed (`whole`) and the particle is inside
/// (`cross_in`), the sign of the doubled area and the part's whole disc (`2π F(1)`: 1 for a
/// kernel of one piece).
#[inline(always)]
fn finish<const TM: u8>(
    sums: [DD; 8],
    whole: bool,
    cross_in: bool,
    area2: Real,
    disc: DD,
) -> Primitives<DD> {
    let terms = Terms::from_bits(TM);
    let [mut m0, m1y, m1x, pp, g0y, g0x, q, r] = sums;
    if !whole && cross_in {
        m0 = m0 + disc.mul_f64(area2.signum());
    }
    let flip = |v: DD| if area2 < 0.0 { -v } else { v };
    let mut p = Primitives {
        m0: flip(m0),
        ..Primitives::zero()
    };
    if terms.m1 {
        p.m1 = [flip(m1y), flip(-m1x)];
    }
    if terms.g0 {
        p.g0 = [flip(-g0y), flip(g0x)];
    }
    if terms.g1 {
        let half = |v: DD| v.mul_f64(0.5);
        let (pp, q, r) = (half(pp), half(q), half(r));
        p.g1 = [flip(m0 - (pp + q)), flip(r), flip(m0 - (pp - q))];
    }
    p
}

/// `(a + b) + c` of the lanes' hi parts, in that order (the same in one pair's lanes and in
/// four pairs').
#[inline(always)]
fn sum3(v: [Real; 3]) -> Real {
    (v[0] + v[1]) + v[2]
}

/// The default precision's path for the primitives `TM` (module docs): a kernel of one piece
/// as one part, a piecewise one as a sum of parts ([`checked_in_parts`]).
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
pub(crate) fn checked<K: Kernel, const TM: u8>(tri: &Triangle, x: Point, h: Real) -> Checked {
    if <K as super::FastPlan>::ONE_ZONE {
        checked_whole::<K, TM>(tri, x, h)
    } else {
        checked_in_parts::<K, TM>(tri, x, h)
    }
}

/// A [`Checked`] with no primitives.
fn none(status: Status) -> Checked {
    Checked {
        status,
        p: Primitives::zero(),
        frame: Frame::ZERO,
        scale: [0.0; 2],
    }
}

/// `2π` in double-double.
const TAU: DD = DD::new(std::f64::consts::TAU, 2.4492935982947064e-16);

/// A piecewise kernel continuous at its breakpoints (the B-splines) as the sum of its
/// one-zone parts ([`super::one_zone`]'s "Piecewise kernels in parts", [`PartDD`]), each
/// part's chords in double-double in its own coordinates `u/b` ([`part_dd`]), in the order
/// and with the outcomes of the fast path's `fast_in_parts`.
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
fn checked_in_parts<K: Kernel, const TM: u8>(tri: &Triangle, x: Point, h: Real) -> Checked {
    let (corners, area2) = match prepare(tri, x, h) {
        Ok(c) => c,
        Err(status) => return none(status),
    };
    let Some(g) = edge_lanes(&corners, area2, 2.0 * K::BREAKPOINTS[0]) else {
        return none(Status::Fallback);
    };
    let n = K::BREAKPOINTS.len();
    let ih = DD::ONE.div_f64(h);
    let mut acc = none(Status::Edges);
    let (tx, a2) = ((tri, x, ih), area2);
    // The outer part (b = 1) first: it decides the triangles beyond the support or holding
    // all of it.
    let outer = if n == 3 {
        part_dd::<PartDD<K, 2>, TM>(&g, &corners, a2, 2, tx, &mut acc)
    } else {
        part_dd::<PartDD<K, 1>, TM>(&g, &corners, a2, 1, tx, &mut acc)
    };
    match outer {
        Status::Edges => {}
        Status::Disc => {
            return Checked {
                frame: Frame::new(tri, x, ih),
                p: Primitives::full_support::<K>(),
                ..none(Status::Disc)
            }
        }
        s => return none(s),
    }
    if part_dd::<PartDD<K, 0>, TM>(&g, &corners, a2, 0, tx, &mut acc) == Status::Fallback
        || (n == 3
            && part_dd::<PartDD<K, 1>, TM>(&g, &corners, a2, 1, tx, &mut acc) == Status::Fallback)
    {
        return none(Status::Fallback);
    }
    acc.frame = Frame::new(tri, x, ih);
    acc
}

/// Part `P` (part `j`, at radius `b = BREAKPOINTS[j]`, 1 for the outer one) of a piecewise
/// kernel added to `acc`: its chords as [`checked_whole`]'s in the coordinates `u/b`
/// (primitives scaled back: `M1` by `b`, `G0` by `1/b`), or its whole disc (`M0 = 2π F_Q(1)`,
/// `G1 = M0 I`) where the particle is inside and no chord reaches into it; the status says
/// which (or that the general path decides).
#[inline(always)]
fn part_dd<P: Piece, const TM: u8>(
    g: &super::one_zone::EdgeLanes,
    corners: &super::Corners,
    area2: Real,
    j: usize,
    (tri, x, ih): (&Triangle, Point, DD),
    acc: &mut Checked,
) -> Status {
    let breaks = <P::K as Kernel>::BREAKPOINTS;
    let outer = j + 1 == breaks.len();
    let b = if outer {
        DD::ONE
    } else {
        DD::new(breaks[j], <P::K as Kernel>::BREAKPOINTS_LO[j])
    };
    let ib = 1.0 / b.hi;
    let disc = TAU * DD::new(P::F1, P::F1_LO);
    let a = &mut acc.p;
    let (live, whole) = match meets::<P, TM>(g, corners, area2 * ib * ib, ib) {
        Meets::Settled(f) => {
            if f.status == Status::Disc {
                a.m0 = a.m0 + disc;
                a.g1[0] = a.g1[0] + disc;
                a.g1[2] = a.g1[2] + disc;
            }
            return f.status;
        }
        Meets::Chords { live, whole, .. } => (live, whole && g.inside(ib)),
    };
    // SAFETY: inlined into the lanes' paths only (`crate::simd`).
    let frame = unsafe { Frame::new(tri, x, if outer { ih } else { ih / b }) };
    let Some((p, [sv, sg])) = one_pair::<P, TM>(&frame, live, whole, area2, disc) else {
        return Status::Fallback;
    };
    a.m0 = a.m0 + p.m0;
    for c in 0..2 {
        a.m1[c] = a.m1[c] + p.m1[c] * b;
        a.g0[c] = a.g0[c] + p.g0[c] / b;
    }
    for c in 0..3 {
        a.g1[c] = a.g1[c] + p.g1[c];
    }
    acc.scale[0] += sv;
    acc.scale[1] += sg * ib + sv;
    Status::Edges
}

/// A kernel of one piece (module docs).
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
fn checked_whole<K: Kernel, const TM: u8>(tri: &Triangle, x: Point, h: Real) -> Checked {
    let (corners, area2) = match prepare(tri, x, h) {
        Ok(c) => c,
        Err(status) => return none(status),
    };
    let Some(g) = edge_lanes(&corners, area2, 2.0) else {
        return none(Status::Fallback);
    };
    let (live, whole) = match meets::<Whole<K, true>, TM>(&g, &corners, area2, 1.0) {
        Meets::Settled(f) if f.status == Status::Disc => {
            // (The frame for the barycentric weights of the whole disc.)
            return Checked {
                frame: Frame::new(tri, x, DD::ONE.div_f64(h)),
                p: Primitives::full_support::<K>(),
                ..none(Status::Disc)
            };
        }
        Meets::Settled(f) => return none(f.status),
        Meets::Chords { live, whole, .. } => (live, whole && g.inside(1.0)),
    };
    let frame = Frame::new(tri, x, DD::ONE.div_f64(h));
    match one_pair::<Whole<K, true>, TM>(&frame, live, whole, area2, DD::ONE) {
        Some((p, [sv, sg])) => Checked {
            status: Status::Edges,
            p,
            frame,
            scale: [sv, sg + sv],
        },
        None => none(Status::Fallback),
    }
}

/// One pair's chords of part `P` in the frame `frame` (its `f64` checks: the `live` chords,
/// all vertices inside, the doubled area `area2`; `disc`, the part's whole disc): the
/// primitives (orientation applied) and the magnitudes of the terms of the values and of
/// the gradients; `None` where the general path decides.
#[inline(always)]
fn one_pair<P: Piece, const TM: u8>(
    frame: &Frame,
    live: F4,
    whole: bool,
    area2: Real,
    disc: DD,
) -> Option<(Primitives<DD>, [Real; 2])> {
    let terms = Terms::from_bits(TM);
    let area_dd = frame.area2();
    let whole_mask = F4::splat(if whole { 1.0 } else { 0.0 }).simd_eq(F4::splat(1.0));
    // SAFETY: inlined into the lanes' paths only (`crate::simd`).
    let e = unsafe { edge_sums::<P, TM>(frame, live, whole_mask) };
    // Whether the particle is inside the triangle, from the double-double cross products
    // (the winding number must agree with the chords' angles, which come from them): a
    // particle within `f64` rounding of an edge's line may fall on either side. Exactly on
    // a line, or a doubled area whose sign the rounding may have flipped: the general path.
    let sides = [lane(&e.cr, 0), lane(&e.cr, 1), lane(&e.cr, 2)];
    if sides.iter().any(|c| c.hi == 0.0) || area_dd.hi * area2 <= 0.0 || e.no_angle.any() {
        return None;
    }
    let cross_in = sides.iter().all(|c| c.hi * area2 > 0.0);
    let at3 = |v: F4| {
        let a = v.to_array();
        sum3([a[0], a[1], a[2]])
    };
    let (mut sv, sg) = (at3(e.sv), at3(e.sg));
    if !whole {
        sv += at3(e.st) + disc.hi;
    }
    let z = DD::ZERO;
    let [a, b, c, d] = if terms.m1 || terms.g1 {
        // SAFETY: as `edge_sums`.
        unsafe { reduce4(e.q[0], e.q[1], e.q[2], e.q[3]) }
    } else {
        // SAFETY: as `edge_sums`.
        [
            unsafe { reduce4(e.q[0], e.q[0], e.q[0], e.q[0]) }[0],
            z,
            z,
            z,
        ]
    };
    let [f, g, h, i] = if terms.g0 || terms.g1 {
        // SAFETY: as `edge_sums`.
        unsafe { reduce4(e.q[4], e.q[5], e.q[6], e.q[7]) }
    } else {
        [z; 4]
    };
    let p = finish::<TM>([a, b, c, d, f, g, h, i], whole, cross_in, area2, disc);
    Some((p, [sv, sg]))
}

/// The four pairs' outcomes of [`checked4`] (lane `l` for pair `l`): the status ([`Status::
/// Edges`] where the lanes settled the pair as [`checked`] would; [`Status::Zero`] for an
/// empty one; [`Status::Fallback`] for every other: the per-pair entry point decides), the
/// primitives, the magnitudes ([`Checked::scale`]), and the frames by edge for
/// [`barycentric4`].
pub(crate) struct Checked4 {
    pub status: [Status; 4],
    pub p: [Primitives<DD>; 4],
    pub scale: [[Real; 2]; 4],
    frames: [Frame; 3],
    area2: [DD; 4],
}

/// [`checked`] for four pairs in lanes, one edge at a time ([`super::pairs`]' layout): the
/// same checks ([`super::pairs::setup`], [`super::pairs::chord_checks`]: the per-pair path's
/// own functions, on four lanes), the same double-double arithmetic lane by lane, and the
/// same sums in the same order, so each pair's result is [`checked`]'s, bit for bit.
#[inline]
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
pub(crate) fn checked4<K: Kernel, const TM: u8>(pairs: &[PairRef; 4]) -> Checked4 {
    let mut out = Checked4 {
        status: [Status::Fallback; 4],
        p: [Primitives::zero(); 4],
        scale: [[0.0; 2]; 4],
        frames: [Frame::ZERO; 3],
        area2: [DD::ZERO; 4],
    };
    let g = super::pairs::setup(pairs, 2.0);
    let k = super::pairs::chord_checks(&g, 1.0);
    let status: [Status; 4] = {
        let on = |m: F4, l: usize| m.to_bitmask() >> l & 1 != 0;
        std::array::from_fn(|l| {
            Status::decide(
                on(g.beyond, l),
                on(g.ok, l),
                on(k.live, l),
                on(g.cross_in, l),
                on(k.fall, l),
            )
        })
    };
    let edges = F4::from(status.map(|s| if s == Status::Edges { 1.0 } else { 0.0 }))
        .simd_eq(F4::splat(1.0));
    for (l, s) in status.iter().enumerate() {
        if *s == Status::Zero {
            out.status[l] = Status::Zero;
        }
    }
    if !edges.any() {
        return out;
    }
    // (`EdgeLanes::inside`.)
    let inside = F4::splat(super::one_zone::INSIDE);
    let whole = k.ra2[0].simd_le(inside) & k.ra2[1].simd_le(inside) & k.ra2[2].simd_le(inside);
    let ih = {
        let i: [DD; 4] = std::array::from_fn(|l| DD::ONE.div_f64(pairs[l].2));
        lanes_of(i)
    };
    let coord = |c: fn(&Point) -> Real, k: usize| {
        F4::from([
            c(&pairs[0].0.vertices[k]),
            c(&pairs[1].0.vertices[k]),
            c(&pairs[2].0.vertices[k]),
            c(&pairs[3].0.vertices[k]),
        ])
    };
    let (vx, vy) = (
        [coord(|p| p.x, 0), coord(|p| p.x, 1), coord(|p| p.x, 2)],
        [coord(|p| p.y, 0), coord(|p| p.y, 1), coord(|p| p.y, 2)],
    );
    let ox = F4::from([pairs[0].1.x, pairs[1].1.x, pairs[2].1.x, pairs[3].1.x]);
    let oy = F4::from([pairs[0].1.y, pairs[1].1.y, pairs[2].1.y, pairs[3].1.y]);
    // (Written out: `array::from_fn`'s closures are left out of line.)
    let frame = |i: usize, j: usize, n: usize| {
        Frame::from_lanes([vx[i], vx[j], vx[n]], [vy[i], vy[j], vy[n]], ox, oy, ih)
    };
    let frames = [frame(0, 1, 2), frame(1, 2, 0), frame(2, 0, 1)];
    let sums = [
        edge_sums::<Whole<K, true>, TM>(&frames[0], k.ch[0].3 & edges, whole),
        edge_sums::<Whole<K, true>, TM>(&frames[1], k.ch[1].3 & edges, whole),
        edge_sums::<Whole<K, true>, TM>(&frames[2], k.ch[2].3 & edges, whole),
    ];
    let add3 = |q: usize| {
        let s = add2(add2(sums[0].q[q], sums[1].q[q]), sums[2].q[q]);
        let (hi, lo) = two_sum(s.0, s.1);
        (hi.to_array(), lo.to_array())
    };
    let terms = Terms::from_bits(TM);
    let zero = ([0.0; 4], [0.0; 4]);
    let need = [
        true,
        terms.m1,
        terms.m1,
        terms.g1,
        terms.g0 || terms.g1,
        terms.g0 || terms.g1,
        terms.g1,
        terms.g1,
    ];
    let q3 = |i: usize| if need[i] { add3(i) } else { zero };
    let q = [q3(0), q3(1), q3(2), q3(3), q3(4), q3(5), q3(6), q3(7)];
    let area = frames[2].area;
    let area2 = g.area2.to_array();
    let lanes3 = |f: fn(&EdgeSums) -> F4| {
        let (a, b, c) = (f(&sums[0]), f(&sums[1]), f(&sums[2]));
        let (a, b, c) = (a.to_array(), b.to_array(), c.to_array());
        [0, 1, 2, 3].map(|l| sum3([a[l], b[l], c[l]]))
    };
    let (sv, st, sg) = (lanes3(|e| e.sv), lanes3(|e| e.st), lanes3(|e| e.sg));
    let (wholes, no_angle) = (
        whole.to_bitmask(),
        (sums[0].no_angle | sums[1].no_angle | sums[2].no_angle).to_bitmask(),
    );
    for l in 0..4 {
        if status[l] != Status::Edges {
            continue;
        }
        let area_dd = lane(&area, l);
        let sides = [
            lane(&sums[0].cr, l),
            lane(&sums[1].cr, l),
            lane(&sums[2].cr, l),
        ];
        let whole = wholes >> l & 1 != 0;
        if sides.iter().any(|c| c.hi == 0.0)
            || area_dd.hi * area2[l] <= 0.0
            || no_angle >> l & 1 != 0
        {
            continue;
        }
        let cross_in = sides.iter().all(|c| c.hi * area2[l] > 0.0);
        let mut v = sv[l];
        if !whole {
            v += st[l] + 1.0;
        }
        let s = |i: usize| DD::new(q[i].0[l], q[i].1[l]);
        let s = [s(0), s(1), s(2), s(3), s(4), s(5), s(6), s(7)];
        out.status[l] = Status::Edges;
        out.p[l] = finish::<TM>(s, whole, cross_in, area2[l], DD::ONE);
        out.scale[l] = [v, sg[l] + v];
        out.area2[l] = area_dd;
    }
    out.frames = frames;
    out
}
/// The barycentric set of a [`Checked`] result ([`Status::Edges`] or [`Status::Disc`]),
/// vertex `i` in lane `i` ([`weights`]), each component rounded once; and how far the
/// weights amplify the primitives' errors (`maxᵢ (|αᵢ| + |βᵢ|₁)`).
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
pub(crate) fn barycentric(c: &Checked, h: Real) -> (TriangleIntegrals, Real) {
    let (f, p) = (&c.frame, &c.p);
    let s = |v: DD| splat_pair((v.hi, v.lo));
    let inv = s(DD::ONE / c.frame.area2());
    let (v, gx, gy, k) = weights(
        [f.qx, f.qy, f.wnx, f.wny],
        inv,
        [
            p.m0, p.m1[0], p.m1[1], p.g0[0], p.g0[1], p.g1[0], p.g1[1], p.g1[2],
        ]
        .map(s),
    );
    let k = k.to_array();
    let round = |v: &Two| -> [Real; 4] { (v.0 + v.1).to_array() };
    let (v, gx, gy) = (round(&v), round(&gx), round(&gy));
    let r = TriangleIntegrals {
        v: [v[0], v[1], v[2]],
        g: [
            Vector::new(gx[0], gy[0]) / h,
            Vector::new(gx[1], gy[1]) / h,
            Vector::new(gx[2], gy[2]) / h,
        ],
        m0: p.m0.to_f64(),
        g0: Vector::new(p.g0[0].to_f64(), p.g0[1].to_f64()) / h,
    };
    (r, k[0].max(k[1]).max(k[2]))
}

/// [`barycentric`] for the pairs of [`checked4`] settled in lanes ([`Status::Edges`]; the
/// other lanes' results are meaningless), one vertex at a time, bit for bit the same.
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
pub(crate) fn barycentric4(c: &Checked4, h: [Real; 4]) -> ([TriangleIntegrals; 4], [Real; 4]) {
    let p = &c.p;
    let inv = |l: usize| {
        if c.status[l] == Status::Edges {
            DD::ONE / c.area2[l]
        } else {
            DD::ZERO
        }
    };
    let inv = lanes_of([inv(0), inv(1), inv(2), inv(3)]);
    // (Written out: `array::from_fn`'s closures are left out of line.)
    let of = |f: fn(&Primitives<DD>) -> DD| lanes_of([f(&p[0]), f(&p[1]), f(&p[2]), f(&p[3])]);
    let prim = [
        of(|p| p.m0),
        of(|p| p.m1[0]),
        of(|p| p.m1[1]),
        of(|p| p.g0[0]),
        of(|p| p.g0[1]),
        of(|p| p.g1[0]),
        of(|p| p.g1[1]),
        of(|p| p.g1[2]),
    ];
    let round = |v: &Two| -> [Real; 4] { (v.0 + v.1).to_array() };
    let mut v = [[0.0; 4]; 3];
    let mut gx = [[0.0; 4]; 3];
    let mut gy = [[0.0; 4]; 3];
    let mut k = [[0.0; 4]; 3];
    for i in 0..3 {
        // (Vertex i's weights come from the edge after it: frame i's `q` and `wn`.)
        let f = &c.frames[i];
        let (vi, gxi, gyi, ki) = weights([f.qx, f.qy, f.wnx, f.wny], inv, prim);
        (v[i], gx[i], gy[i], k[i]) = (round(&vi), round(&gxi), round(&gyi), ki.to_array());
    }
    let r = |l: usize| {
        let p = &p[l];
        TriangleIntegrals {
            v: [v[0][l], v[1][l], v[2][l]],
            g: [
                Vector::new(gx[0][l], gy[0][l]) / h[l],
                Vector::new(gx[1][l], gy[1][l]) / h[l],
                Vector::new(gx[2][l], gy[2][l]) / h[l],
            ],
            m0: p.m0.to_f64(),
            g0: Vector::new(p.g0[0].to_f64(), p.g0[1].to_f64()) / h[l],
        }
    };
    let km = |l: usize| k[0][l].max(k[1][l]).max(k[2][l]);
    ([r(0), r(1), r(2), r(3)], [km(0), km(1), km(2), km(3)])
}

/// `Vᵢ = αᵢ M0 + βᵢ·M1`, `h Gᵢ = αᵢ G0 + G1 βᵢ` with `αᵢ = (uⱼ × wⱼ)/2A`,
/// `βᵢ = (−wⱼ,y, wⱼ,x)/2A` (`j = i + 1`; `crate::edge::barycentric`'s), all in double-double,
/// from `[uⱼ,x, uⱼ,y, wⱼ,x, wⱼ,y]`, `1/2A` and the primitives `[M0, M1 (2), G0 (2), G1 (xx,
/// xy, yy)]`; and `|αᵢ| + |βᵢ|₁`.
#[inline(always)]
fn weights(uw: [Two; 4], inv: Two, p: [Two; 8]) -> (Two, Two, Two, F4) {
    let [ux, uy, wx, wy] = uw;
    let [m0, m1x, m1y, g0x, g0y, xx, xy, yy] = p;
    let alpha = mul2(sub2(mul2(ux, wy), mul2(uy, wx)), inv);
    let (bx, by) = (mul2(neg2(wy), inv), mul2(wx, inv));
    let v = add2(mul2(alpha, m0), add2(mul2(bx, m1x), mul2(by, m1y)));
    let gx = add2(mul2(alpha, g0x), add2(mul2(xx, bx), mul2(xy, by)));
    let gy = add2(mul2(alpha, g0y), add2(mul2(xy, bx), mul2(yy, by)));
    (v, gx, gy, alpha.0.abs() + bx.0.abs() + by.0.abs())
}

#[cfg(test)]
mod tests {
    use super::{atan2_lanes, lanes_of};
    use crate::dd::DD;

    /// `atan2(y, x)` of four pairs by [`atan2_lanes`].
    fn atan2_of(p: [(DD, DD); 4]) -> [DD; 4] {
        assert!(crate::simd::lanes(), "the tests run where the lanes do");
        // SAFETY: checked just above.
        let r = unsafe { atan2_lanes(lanes_of(p.map(|p| p.0)), lanes_of(p.map(|p| p.1))) };
        let (h, l) = (r.0.to_array(), r.1.to_array());
        [0, 1, 2, 3].map(|k| DD::from_f64(h[k]) + DD::from_f64(l[k]))
    }

    /// `atan2_lanes` against `DD::atan2` (Newton on `sin`/`cos`, independent) over every
    /// octant, with lo parts, and the table's half steps.
    #[test]
    fn atan2_agrees_with_the_newton_form() {
        let mut s = 12345u64;
        let mut next = || super::super::simd::tests::lcg(&mut s) * 2.0 - 1.0;
        for _ in 0..500 {
            let mut p = [(DD::ZERO, DD::ZERO); 4];
            for q in &mut p {
                let (y, x) = (next(), next());
                *q = (
                    DD::from_f64(y) + DD::from_f64(y * 1e-17 * next()),
                    DD::from_f64(x) + DD::from_f64(1e-20),
                );
            }
            for (a, (y, x)) in atan2_of(p).into_iter().zip(p) {
                let b = DD::atan2(y, x);
                let e = (a - b).abs().hi;
                assert!(
                    e <= 1e-30 * a.hi.abs().max(1.0),
                    "atan2({y:?}, {x:?}): {a:?} vs {b:?}"
                );
            }
        }
        for k in (0..=512).step_by(4) {
            let p = [0, 1, 2, 3].map(|j| {
                let y = DD::from_f64((k + j) as f64);
                let x = DD::from_f64(if j == 3 { -512.0 } else { 512.0 });
                (y, x)
            });
            for (a, (y, x)) in atan2_of(p).into_iter().zip(p) {
                let e = (a - DD::atan2(y, x)).abs().hi;
                assert!(e <= 1e-31, "k = {k}: {e:e}");
            }
        }
    }
}
